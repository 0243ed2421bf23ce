*KEYWORD
*TITLE
still water in a rigid container (2D)
$ A water column 0.5 m deep and 1 m wide (20 particles over the depth) settles under
$ gravity with global damping in a container of three rigid plane elements (*MAT_RIGID,
$ every DOF held) met through *CONTACT_AUTOMATIC_NODES_TO_SURFACE. It settles to the
$ height of the same tank between symmetry planes and the container carries the water's
$ weight (docs/validation.md, *Structures*). ParaView: open tank_rigid_container_2d.pvd and
$ tank_rigid_container_2d_surfaces.pvd together. Units: m, kg, s.
*CONTROL_TERMINATION
       0.6
*CONTROL_TIMESTEP
                 0.9
*CONTROL_SPH
         1                             2
         0         0
*CONTROL_BULK_VISCOSITY
     1e-20      0.02
*DATABASE_BINARY_D3PLOT
       0.1
*PART
water
         1         1         1         1
*SECTION_SPH
         1       1.3       0.2       2.0                                        
*MAT_NULL
         1    1000.0    -1e+09       0.0
*EOS_MURNAGHAN
         1       7.070071.4286
*DEFINE_SPH_MESH_BOX
       0.0       0.0       0.0       1.0       0.5       1.0
         1        40        20         1
*LOAD_BODY_Y
         1      9.81
*DEFINE_CURVE
         1
        0.000000e+00        1.000000e+00
        1.000000e+03        1.000000e+00
*DAMPING_GLOBAL
         0      40.0
*PART
container
         2         2         2
*SECTION_SHELL
         2        13
       1.0       1.0       1.0       1.0
*MAT_RIGID
         2    7850.0     2e+11       0.3
       1.0       7.0       7.0
*NODE
       1 -5.00000000e-02 -5.00000000e-02  0.00000000e+00
       2  1.05000000e+00 -5.00000000e-02  0.00000000e+00
       3  1.05000000e+00  0.00000000e+00  0.00000000e+00
       4 -5.00000000e-02  0.00000000e+00  0.00000000e+00
       5 -5.00000000e-02  0.00000000e+00  0.00000000e+00
       6  0.00000000e+00  0.00000000e+00  0.00000000e+00
       7  0.00000000e+00  7.50000000e-01  0.00000000e+00
       8 -5.00000000e-02  7.50000000e-01  0.00000000e+00
       9  1.00000000e+00  0.00000000e+00  0.00000000e+00
      10  1.05000000e+00  0.00000000e+00  0.00000000e+00
      11  1.05000000e+00  7.50000000e-01  0.00000000e+00
      12  1.00000000e+00  7.50000000e-01  0.00000000e+00
*ELEMENT_SHELL
       1       2       1       2       3       4
       2       2       5       6       7       8
       3       2       9      10      11      12
*CONTACT_AUTOMATIC_NODES_TO_SURFACE
         1         2         3         3



*END
