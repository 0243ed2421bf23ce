*KEYWORD
$ Modelled on the public SPH bird-strike deck "SPH / TP 3 Bird Impact": an SPH bird hits a
$ deformable blade carried by a spinning rigid hub. The hub is a rigid shell part with
$ *PART_INERTIA, held by *MAT_RIGID CMO 1 in all but its spin (CON2 4), spun by
$ *BOUNDARY_PRESCRIBED_MOTION_RIGID (DOF 7); the blade's root nodes ride on it
$ (*CONSTRAINED_EXTRA_NODES_SET). The deformable blade is a co-rotational Hughes-Liu
$ shell (ELFORM 11). The bird (part 101, the contact's slave part, SSTYP 3) is thrown at
$ the blade at 100 m/s; the blade's root nodes 1 and 2 are the hub's too. What a run must
$ show: tests/test_run_structures.py.
*TITLE
rotor and bird
*CONTROL_TERMINATION
  0.001000
*CONTROL_SPH
$*    ncbs     boxid        dt       dim    memory      form     start      maxv
         1       101       0.0         0         0         0       0.0       0.0
*DEFINE_BOX
       101      -1.0       1.0      -1.0       1.0      -1.0       1.0
*CONTACT_AUTOMATIC_NODES_TO_SURFACE_TITLE
         1 bird on blade
       101         1         3         2
       0.0       0.0       0.0       0.0       0.0         0       0.0       0.0
       0.0       0.0       0.0       0.0       0.0       0.0       0.0       0.0
         1  0.100000         0       0.0       0.0         0         3
*SET_PART_LIST
         1
         1         2
*DEFINE_CURVE
         1
                 0.0        -546.6400146
              1000.0        -546.6400146
*PART
blade
         1         1         1
*SECTION_SHELL
         1        11       0.0         5         0       0.0
  0.003000  0.003000  0.003000  0.003000
*MAT_PIECEWISE_LINEAR_PLASTICITY
         1    4000.0    2.0E11       0.3    1.0E08
*PART_INERTIA
hub
         2         2         2
       0.0       0.0     0.125      0.13
  0.001383  3.372E-4  1.119E-7  9.352E-4 -1.491E-7  6.961E-4
       0.0       0.0       0.0       0.0       0.0    -546.6
*SECTION_SHELL
         2        11       0.0         5         0       0.0
  0.003000  0.003000  0.003000  0.003000
*MAT_RIGID
         2    4000.0    2.0E11       0.3
  1.000000  7.000000  4.000000
       0.0       0.0       0.0       0.0       0.0       0.0
*BOUNDARY_PRESCRIBED_MOTION_RIGID
         2         7         0         1       1.0         0       0.0       0.0
*CONSTRAINED_EXTRA_NODES_SET
         2         1
*SET_NODE_LIST
         1
         1         2
*NODE
       1            0.05            -0.1             0.1
       2            0.05             0.1             0.1
       3             0.5             0.1             0.1
       4             0.5            -0.1             0.1
       5           -0.05            -0.1             0.1
       6           -0.05             0.1             0.1
*ELEMENT_SHELL
       1       1       1       4       3       2
       2       2       5       1       2       6
*PART
bird
       101       101         3         1
*SECTION_SPH
       101       1.2
*MAT_NULL
         3     900.0
*EOS_GRUNEISEN
         1    1480.0      1.92       0.0       0.0      0.10
*DEFINE_SPH_MESH_BOX
      0.20     -0.05      0.15      0.05      0.05      0.05
       101         5         5         5
*INITIAL_VELOCITY_GENERATION
       101         2       0.0       0.0       0.0    -100.0
       0.0       0.0       0.0       0.0       0.0       1.0
*END
