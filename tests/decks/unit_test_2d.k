*KEYWORD
$ A 2D SPH impact modelled on LS-DYNA's own 2D SPH unit test: 25 aluminium particles
$ (x spacing 0.2116667, y spacing 0.1905) moving at 50 into a rigid wall at x = 0.
$ Written as a pre-processor writes it: 0.0 in every default field, a node-set range far
$ wider than the nodes, controls for parts the scene does not have. LS-DYNA R12.2.1 ran
$ the original and printed h0 = 0.2476504 (CSLH 1.3 x 0.1905), hmin 0.4953E-01 and
$ hmax 0.4953E+00 in its d3hsp.
*TITLE
SPH unit test, 2D
*CONTROL_CONTACT
$   slsfac    rwpnal    islchk    shlthk    penopt    thkchg     orien    enmass
       0.0       0.0         1         0         1         0         1         0
         0         0         0         0       0.0         0         0         0
*CONTROL_CPU
       0.0
*CONTROL_DAMPING
         0       0.0       0.0       0.0       0.0         0       0.0         0
*CONTROL_ENERGY
         2         2         2         1         2         1         1         1
*CONTROL_OUTPUT
         0         0         0         0       0.0         0       100      5000
*CONTROL_SPH
$     ncbs     boxid        dt      idim   nmneigh      form     start      maxv
         0         0       0.0         2         0         0       0.0       0.0
*CONTROL_TERMINATION
     0.035         0       0.0       0.0       0.0         0
*CONTROL_TIMESTEP
       0.0       0.9         0       0.0       0.0         0         0         0
*DATABASE_GLSTAT
4.00000E-4         2         0         1
*DATABASE_MATSUM
4.00000E-4         2         0         1
*DATABASE_RCFORC
4.00000E-4         2         0         1
*DATABASE_RWFORC
4.00000E-4         2         0         1
*DATABASE_SLEOUT
4.00000E-4         2         0         1
*DATABASE_BINARY_D3PLOT
     0.004         0         0         0         0
*DATABASE_EXTENT_BINARY
         0         0         0         0         1         1         1         1
         0         0         0         1         1         1         2         1
*MAT_PLASTIC_KINEMATIC
$      mid        ro         e        pr      sigy      etan      beta
         1   0.00271   68900.0      0.33     117.0       6.8       1.0
       0.0       0.0       0.0       0.0
*MAT_PLASTIC_KINEMATIC
$      mid        ro         e        pr      sigy      etan      beta
         2   0.00271   68900.0      0.33     117.0       6.8       1.0
       0.0       0.0       0.0       0.0
*INITIAL_VELOCITY
         0         0         0         0         0
     -50.0       0.0       0.0       0.0       0.0       0.0
*PART

       101       101         1         0         0         0         0         0
*SECTION_SPH
$    secid      cslh      hmin      hmax    sphini     death     start   sphkern
       101       1.3       0.0       0.0       0.0       0.0       0.0         0
*RIGIDWALL_PLANAR_ID
         1
         0         0         0       0.0       0.01.00000E20       1.0
       0.0       0.0       0.0       1.0       0.0       0.0       0.0       0.0
*SET_NODE_LIST_GENERATE
       101       0.0       0.0       0.0       0.0MECH               1
   1000001   1004800         0         0         0         0         0         0
*NODE
 1001801       0.4998333       -11.04725             0.0       0       0
 1001802       0.7115000       -11.04725             0.0       0       0
 1001803       0.9231667       -11.04725             0.0       0       0
 1001804       1.1348334       -11.04725             0.0       0       0
 1001805       1.3465001       -11.04725             0.0       0       0
 1001921       0.4998333       -10.85675             0.0       0       0
 1001922       0.7115000       -10.85675             0.0       0       0
 1001923       0.9231667       -10.85675             0.0       0       0
 1001924       1.1348334       -10.85675             0.0       0       0
 1001925       1.3465001       -10.85675             0.0       0       0
 1002041       0.4998333       -10.66625             0.0       0       0
 1002042       0.7115000       -10.66625             0.0       0       0
 1002043       0.9231667       -10.66625             0.0       0       0
 1002044       1.1348334       -10.66625             0.0       0       0
 1002045       1.3465001       -10.66625             0.0       0       0
 1002161       0.4998333       -10.47575             0.0       0       0
 1002162       0.7115000       -10.47575             0.0       0       0
 1002163       0.9231667       -10.47575             0.0       0       0
 1002164       1.1348334       -10.47575             0.0       0       0
 1002165       1.3465001       -10.47575             0.0       0       0
 1002281       0.4998333       -10.28525             0.0       0       0
 1002282       0.7115000       -10.28525             0.0       0       0
 1002283       0.9231667       -10.28525             0.0       0       0
 1002284       1.1348334       -10.28525             0.0       0       0
 1002285       1.3465001       -10.28525             0.0       0       0
*ELEMENT_SPH
 1001801     101    1.092741e-04       0
 1001802     101    1.092741e-04       0
 1001803     101    1.092741e-04       0
 1001804     101    1.092741e-04       0
 1001805     101    1.092741e-04       0
 1001921     101    1.092741e-04       0
 1001922     101    1.092741e-04       0
 1001923     101    1.092741e-04       0
 1001924     101    1.092741e-04       0
 1001925     101    1.092741e-04       0
 1002041     101    1.092741e-04       0
 1002042     101    1.092741e-04       0
 1002043     101    1.092741e-04       0
 1002044     101    1.092741e-04       0
 1002045     101    1.092741e-04       0
 1002161     101    1.092741e-04       0
 1002162     101    1.092741e-04       0
 1002163     101    1.092741e-04       0
 1002164     101    1.092741e-04       0
 1002165     101    1.092741e-04       0
 1002281     101    1.092741e-04       0
 1002282     101    1.092741e-04       0
 1002283     101    1.092741e-04       0
 1002284     101    1.092741e-04       0
 1002285     101    1.092741e-04       0
*END
