*KEYWORD
*TITLE
Water cube thrown spinning at a rigid wall (*INITIAL_VELOCITY_GENERATION)
$ Modelled on the public high-velocity impact decks that give an SPH projectile its speed
$ with *INITIAL_VELOCITY_GENERATION (STYP 2: a part). Here the cube also spins about the
$ vertical axis through its centre, so every particle's initial velocity has a closed form:
$ v = (VX, VY, VZ) + OMEGA n x (x - c). Units: m, kg, s.
*PARAMETER_DUPLICATION
$#   dflag
         1
*PARAMETER
$ the second definition of V is ignored with a warning (DFLAG 1)
R V           -100.0R OMEGA        400.0R TSS            0.9
R V           -999.0
*PARAMETER_EXPRESSION
R K0       1000.0*1480.0**2/7.0
*CONTROL_TERMINATION
$#  endtim    endcyc     dtmin    endeng    endmas
   2.0E-04         0       0.0       0.0       0.0
*CONTROL_TIMESTEP
$#  dtinit    tssfac      isdo    tslimt     dt2ms      lctm
       0.0      &TSS         0       0.0       0.0         0
*CONTROL_SPH
$#    ncbs     boxid        dt      idim   nmneigh      form     start      maxv
         1         0       0.0         3       150         0       0.0       0.0
*DATABASE_BINARY_D3PLOT
   1.0E-04
*DATABASE_GLSTAT
   5.0E-05
*PART
projectile
$#     pid     secid       mid     eosid
         7         3         5         2
*SECTION_SPH_TITLE
projectile section
$#   secid      cslh      hmin      hmax    sphini     death     start   sphkern
         3       1.2       0.2       2.0
*MAT_NULL_TITLE
water
$#     mid        ro        pc        mu
         5    1000.0       0.0       0.0
*EOS_MURNAGHAN_TITLE
Tait water
$#   eosid     gamma        k0
         2       7.0       &K0
*DEFINE_SPH_MESH_BOX_TITLE
cube of 6 x 6 x 6 particles, 0.06 m wide, centred on (0, 0, 0.05)
$#    xmin      ymin      zmin      xlen      ylen      zlen
     -0.03     -0.03      0.02      0.06      0.06      0.06
$#    ipid        nx        ny        nz
         7         6         6         6
*INITIAL_VELOCITY_GENERATION
$#      id      styp     omega        vx        vy        vz     ivatn      icid
         7         2    &OMEGA       0.0       0.0        &V         0         0
$#      xc        yc        zc        nx        ny        nz     phase    irigid
       0.0       0.0      0.05       0.0       0.0       1.0         0         0
*RIGIDWALL_PLANAR_ID
         1 floor
$#    nsid    nsidex     boxid    offset     birth     death     rwksf
         0         0         0       0.0       0.0       0.0       1.0
$#      xt        yt        zt        xh        yh        zh      fric
       0.0       0.0       0.0       0.0       0.0       1.0       0.0
*END
