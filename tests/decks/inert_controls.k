*KEYWORD
$ A 2D water column with the controls real decks carry for parts the scene does not have.
$ Each card below marked "inert" changes nothing in an SPH fluid scene: the run must be
$ bit-identical to the same deck without them (tests/test_deck_corpus.py strips them).
*TITLE
water column with inert controls
*CONTROL_TERMINATION
      0.02
*CONTROL_TIMESTEP
       0.0       0.9
*CONTROL_SPH
$    ncbs     boxid        dt      idim   nmneigh      form     start      maxv
         5         0       0.0         2       300         0       0.0       0.0
$    cont     deriv       ini     ishow     ierod     icont     iavis     isymp
         0         0         1         1         0         0         0        20
*CONTROL_BULK_VISCOSITY
   1.0E-20      0.05
*DATABASE_BINARY_D3PLOT
      0.01
*DATABASE_GLSTAT
     0.005
$ inert from here
*CONTROL_CONTACT
       0.1       0.0         1         0         1         0         1         0
*CONTROL_SHELL
      20.0         1        -1         1         2         2         1
*CONTROL_SOLID
         1         0         0         0         0
*CONTROL_HOURGLASS
         1       0.1
*HOURGLASS
         9         4      0.05
*CONTROL_ACCURACY
         1         4         0         0
*CONTROL_SOLUTION
         0
*CONTROL_DYNAMIC_RELAXATION
       250     0.001     0.995       0.0       0.0         0       0.0         0
*CONTROL_IMPLICIT_GENERAL
         0       0.0
*CONTROL_STRUCTURED
*CONTROL_RIGID
         0         0
*CONTROL_PARALLEL
         2         0         1
*CONTROL_MPP_DECOMPOSITION_METHOD
RCB
*CONTROL_ENERGY
         2         2         2         2
*CONTROL_OUTPUT
         1         3
*DATABASE_SPHOUT
     0.001
*DATABASE_MATSUM
     0.001
$ inert up to here
*PART
water
$#     pid     secid       mid     eosid      hgid
         1         1         1         1         9
*SECTION_SPH
         1       1.3       0.2       2.0
*MAT_NULL
         1    1000.0       0.0     0.001
*EOS_MURNAGHAN
         1       7.0  5.7143E6
*DEFINE_SPH_MESH_BOX
       0.0       0.0       0.0       0.1       0.2       1.0
         1        10        20         1
*LOAD_BODY_Y
         1      9.81
*DEFINE_CURVE
         1
                 0.0                 1.0
               100.0                 1.0
*BOUNDARY_SPH_SYMMETRY_PLANE
       0.0       0.0       0.0       1.0       0.0       0.0
       0.0       0.0       0.0       0.0       1.0       0.0
       0.3       0.0       0.0      -1.0       0.0       0.0
*END
