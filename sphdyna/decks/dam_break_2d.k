*KEYWORD
*TITLE
2D dam break: water column L x 2L collapsing in a 4L-wide tank (Koshizuka & Oka 1996)
$ Units: m, kg, s.  L = 0.146 m.  Walls are symmetry planes (mirror particles).
*PARAMETER
$#  prmr1      val1     prmr2      val2     prmr3      val3
R L            0.146R G             9.81I NX              40
*PARAMETER_EXPRESSION
R H        2.0*&L
R W        4.0*&L
I NY       2*&NX
R C0       10.0*sqrt(&G*&H)
R K0       1000.0*&C0*&C0/7.0
R WM       &W-1.0
*CONTROL_TERMINATION
$#  endtim    endcyc     dtmin    endeng    endmas
      0.40
*CONTROL_TIMESTEP
$#  dtinit    tssfac
                 0.9
*CONTROL_SPH
$#    ncbs     boxid        dt      idim
         1                             2
*CONTROL_BULK_VISCOSITY
$ Q1 = 0 would read as the default 1.5 (LS-DYNA takes 0 as the default): 1.0E-20 switches
$ the quadratic term off
$#      q1        q2
   1.0E-20      0.05
*DATABASE_BINARY_D3PLOT
$#      dt
      0.02
*DATABASE_GLSTAT
      0.01
*PART
water column
$#     pid     secid       mid     eosid
         1         1         1         1
*SECTION_SPH
$#   secid      cslh      hmin      hmax    sphini     death     start   sphkern
         1       1.3       0.2       2.0
*MAT_NULL
$#     mid        ro        pc        mu
         1    1000.0       0.0     0.001
*EOS_MURNAGHAN
$#   eosid     gamma        k0
         1       7.0       &K0
*DEFINE_SPH_MESH_BOX
$#    xmin      ymin      zmin      xlen      ylen      zlen
       0.0       0.0       0.0        &L        &H       1.0
$#    ipid        nx        ny        nz
         1       &NX       &NY         1
*LOAD_BODY_Y
$#    lcid        sf
         1        &G
*DEFINE_CURVE
$#    lcid      sidr       sfa       sfo
         1
                 0.0                 1.0
               100.0                 1.0
*BOUNDARY_SPH_SYMMETRY_PLANE
$#     vtx       vty       vtz       vhx       vhy       vhz
       0.0       0.0       0.0       1.0       0.0       0.0
       0.0       0.0       0.0       0.0       1.0       0.0
        &W       0.0       0.0       &WM       0.0       0.0
*END
