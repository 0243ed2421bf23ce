class RunError(Exception):
    """The run itself failed (blow-up, non-finite state): reported as one line, exit code 3."""
