from sphdyna.cli import main

main()
