*KEYWORD
*TITLE
elastic gate dam break (Antoci et al. 2007), quasi-2D
$ The elastic gate of Antoci, Gallati & Sibilla (2007), Comput. Struct. 85, 879-890:
$ a water column A = 0.1 m wide and H = 0.14 m high (rho 1000) is held by a rubber
$ gate L = 0.079 m long and S = 0.005 m thick (rho 1100, E 12 MPa, nu 0.4, the
$ values the paper gives as cited by the FSI literature; other codes' set-ups use
$ E 10 MPa, nu 0.49) clamped at its top and free at its bottom, which starts at
$ the floor. At t = 0 the water is released (gravity on) and pushes the gate open;
$ the measured horizontal and vertical displacement of the free end over 0-0.4 s
$ is in tests/data/antoci_gate/ (docs/validation.md, *Elastic gate*).
$ The model is a quasi-2D slice: NZ particle layers in z between the symmetry
$ planes z = 0 and z = NZ DX; the gate is a strip of Belytschko-Tsay shells on
$ x = A + S/2 spanning the slab, every node held in z and in its rotations about
$ x and y (plane strain, bending about z), the nodes from y = L up (the clamp and
$ the tank wall above it, up to 0.16 m) held in every DOF. The water meets the
$ gate through *CONTACT_AUTOMATIC_NODES_TO_SURFACE (the particles as slaves, their
$ offset half a spacing plus half the shell's thickness: the lattice touches the
$ gate's face); the floor y = 0 and the back wall x = 0 are symmetry planes; the
$ tank beyond the gate is open. Node 1 is the gate's free end (nodout).
$ The water starts at rest at its reference density (no hydrostatic start): its
$ sound speed c0 = 70 m/s makes the ringing this sets off (period 4 H / c0 = 8 ms)
$ short against the gate's first period (68 ms dry); the shells' step (c = 114 m/s
$ in rubber) is the run's step, so c0 costs nothing here.
$ Units: m, kg, s.
$ This deck: DX = 0.005 m (20 x 28 x 3 particles), c0 = 70 m/s,
$ 16 shells along the gate; sphdyna.validation.gate.gate_deck writes it at other DX.
*CONTROL_TERMINATION
       0.4
*CONTROL_TIMESTEP
                 0.9
*CONTROL_SPH
         1                             3
*DATABASE_BINARY_D3PLOT
      0.02
*DATABASE_GLSTAT
     0.002
*DATABASE_NODOUT
     0.002
*DATABASE_HISTORY_NODE
         1
*PART
water
         1         1         1         1
*SECTION_SPH
         1       1.2       0.2       2.0
*MAT_NULL
         1    1000.0    -1e+09       0.0
*EOS_MURNAGHAN
         1       7.0  700000.0
*DEFINE_SPH_MESH_BOX
       0.0       0.0       0.0       0.1      0.14     0.015
         1        20        28         3
*LOAD_BODY_Y
         1      9.81
*DEFINE_CURVE
         1
        0.000000e+00        1.000000e+00
        1.000000e+03        1.000000e+00
$ floor, back wall and the slab's two faces; tail -> head points into the water
*BOUNDARY_SPH_SYMMETRY_PLANE
       0.0       0.0       0.0       0.0       1.0       0.0
       0.0       0.0       0.0       1.0       0.0       0.0
       0.0       0.0       0.0       0.0       0.0       1.0
       0.0       0.0     0.015       0.0       0.0    -0.985
*PART
rubber gate
         2         2         2
*SECTION_SHELL
         2         20.83333333         2
     0.005     0.005     0.005     0.005
*MAT_ELASTIC
         2    1100.012000000.0       0.4
*CONTROL_HOURGLASS
         1       0.1
*NODE
       1  1.02500000e-01  0.00000000e+00  0.00000000e+00
       2  1.02500000e-01  0.00000000e+00  1.50000000e-02
       3  1.02500000e-01  4.93750000e-03  0.00000000e+00
       4  1.02500000e-01  4.93750000e-03  1.50000000e-02
       5  1.02500000e-01  9.87500000e-03  0.00000000e+00
       6  1.02500000e-01  9.87500000e-03  1.50000000e-02
       7  1.02500000e-01  1.48125000e-02  0.00000000e+00
       8  1.02500000e-01  1.48125000e-02  1.50000000e-02
       9  1.02500000e-01  1.97500000e-02  0.00000000e+00
      10  1.02500000e-01  1.97500000e-02  1.50000000e-02
      11  1.02500000e-01  2.46875000e-02  0.00000000e+00
      12  1.02500000e-01  2.46875000e-02  1.50000000e-02
      13  1.02500000e-01  2.96250000e-02  0.00000000e+00
      14  1.02500000e-01  2.96250000e-02  1.50000000e-02
      15  1.02500000e-01  3.45625000e-02  0.00000000e+00
      16  1.02500000e-01  3.45625000e-02  1.50000000e-02
      17  1.02500000e-01  3.95000000e-02  0.00000000e+00
      18  1.02500000e-01  3.95000000e-02  1.50000000e-02
      19  1.02500000e-01  4.44375000e-02  0.00000000e+00
      20  1.02500000e-01  4.44375000e-02  1.50000000e-02
      21  1.02500000e-01  4.93750000e-02  0.00000000e+00
      22  1.02500000e-01  4.93750000e-02  1.50000000e-02
      23  1.02500000e-01  5.43125000e-02  0.00000000e+00
      24  1.02500000e-01  5.43125000e-02  1.50000000e-02
      25  1.02500000e-01  5.92500000e-02  0.00000000e+00
      26  1.02500000e-01  5.92500000e-02  1.50000000e-02
      27  1.02500000e-01  6.41875000e-02  0.00000000e+00
      28  1.02500000e-01  6.41875000e-02  1.50000000e-02
      29  1.02500000e-01  6.91250000e-02  0.00000000e+00
      30  1.02500000e-01  6.91250000e-02  1.50000000e-02
      31  1.02500000e-01  7.40625000e-02  0.00000000e+00
      32  1.02500000e-01  7.40625000e-02  1.50000000e-02
      33  1.02500000e-01  7.90000000e-02  0.00000000e+00
      34  1.02500000e-01  7.90000000e-02  1.50000000e-02
      35  1.02500000e-01  8.40625000e-02  0.00000000e+00
      36  1.02500000e-01  8.40625000e-02  1.50000000e-02
      37  1.02500000e-01  8.91250000e-02  0.00000000e+00
      38  1.02500000e-01  8.91250000e-02  1.50000000e-02
      39  1.02500000e-01  9.41875000e-02  0.00000000e+00
      40  1.02500000e-01  9.41875000e-02  1.50000000e-02
      41  1.02500000e-01  9.92500000e-02  0.00000000e+00
      42  1.02500000e-01  9.92500000e-02  1.50000000e-02
      43  1.02500000e-01  1.04312500e-01  0.00000000e+00
      44  1.02500000e-01  1.04312500e-01  1.50000000e-02
      45  1.02500000e-01  1.09375000e-01  0.00000000e+00
      46  1.02500000e-01  1.09375000e-01  1.50000000e-02
      47  1.02500000e-01  1.14437500e-01  0.00000000e+00
      48  1.02500000e-01  1.14437500e-01  1.50000000e-02
      49  1.02500000e-01  1.19500000e-01  0.00000000e+00
      50  1.02500000e-01  1.19500000e-01  1.50000000e-02
      51  1.02500000e-01  1.24562500e-01  0.00000000e+00
      52  1.02500000e-01  1.24562500e-01  1.50000000e-02
      53  1.02500000e-01  1.29625000e-01  0.00000000e+00
      54  1.02500000e-01  1.29625000e-01  1.50000000e-02
      55  1.02500000e-01  1.34687500e-01  0.00000000e+00
      56  1.02500000e-01  1.34687500e-01  1.50000000e-02
      57  1.02500000e-01  1.39750000e-01  0.00000000e+00
      58  1.02500000e-01  1.39750000e-01  1.50000000e-02
      59  1.02500000e-01  1.44812500e-01  0.00000000e+00
      60  1.02500000e-01  1.44812500e-01  1.50000000e-02
      61  1.02500000e-01  1.49875000e-01  0.00000000e+00
      62  1.02500000e-01  1.49875000e-01  1.50000000e-02
      63  1.02500000e-01  1.54937500e-01  0.00000000e+00
      64  1.02500000e-01  1.54937500e-01  1.50000000e-02
      65  1.02500000e-01  1.60000000e-01  0.00000000e+00
      66  1.02500000e-01  1.60000000e-01  1.50000000e-02
*ELEMENT_SHELL
       1       2       1       3       4       2
       2       2       3       5       6       4
       3       2       5       7       8       6
       4       2       7       9      10       8
       5       2       9      11      12      10
       6       2      11      13      14      12
       7       2      13      15      16      14
       8       2      15      17      18      16
       9       2      17      19      20      18
      10       2      19      21      22      20
      11       2      21      23      24      22
      12       2      23      25      26      24
      13       2      25      27      28      26
      14       2      27      29      30      28
      15       2      29      31      32      30
      16       2      31      33      34      32
      17       2      33      35      36      34
      18       2      35      37      38      36
      19       2      37      39      40      38
      20       2      39      41      42      40
      21       2      41      43      44      42
      22       2      43      45      46      44
      23       2      45      47      48      46
      24       2      47      49      50      48
      25       2      49      51      52      50
      26       2      51      53      54      52
      27       2      53      55      56      54
      28       2      55      57      58      56
      29       2      57      59      60      58
      30       2      59      61      62      60
      31       2      61      63      64      62
      32       2      63      65      66      64
$ every gate node: z and the rotations about x and y held (plane strain)
*SET_NODE_LIST_GENERATE
         1
         1        66
*BOUNDARY_SPC_SET
         1         0         0         0         1         1         1         0
$ the clamp and the tank wall above it: every DOF held
*SET_NODE_LIST_GENERATE
         2
        33        66
*BOUNDARY_SPC_SET
         2         0         1         1         1         1         1         1
*CONTACT_AUTOMATIC_NODES_TO_SURFACE_TITLE
         1water on gate
         1         2         3         3


*END
