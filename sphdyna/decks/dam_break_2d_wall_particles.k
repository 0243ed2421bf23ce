*KEYWORD
*TITLE
2D dam break with wall particles: the column L x 2L of dam_break_2d.k, walls made of fixed SPH particles
$ Units: m, kg, s.  L = 0.146 m (Koshizuka & Oka 1996; Martin & Moyce 1952).
$
$ The same water column, tank and physics as decks/dam_break_2d.k; only the walls differ.
$ There they are symmetry planes (mirror particles): a frictionless floor. Here they are
$ NL layers of SPH particles on the fluid's lattice, every degree of freedom fixed
$ (*BOUNDARY_SPC_SET): "dynamic boundary" particles (Crespo et al. 2007), the wall model of
$ DualSPHysics and PySPH's dam break. Their density follows continuity, the pressure they
$ build repels the fluid, and as they never move the artificial viscosity between them and
$ the fluid acts as a wall friction.
$
$ That friction is numerical: it scales with the spacing, so it weakens as NX grows and the
$ front tends to the free-slip result. docs/validation.md charts both. Like any dynamic
$ boundary the walls let a few particles sink into their first layer (up to half a spacing
$ here), never through.
$
$ Node ids: the mesh boxes number their particles consecutively from 1 in the order below
$ (water first), so the wall particles are ids NX*NY+1 .. NTOT.
*PARAMETER
$#  prmr1      val1     prmr2      val2     prmr3      val3
R L            0.146R G             9.81I NX              40I NL               3
*PARAMETER_EXPRESSION
R H        2.0*&L
R W        4.0*&L
R HW       4.0*&L
I NY       2*&NX
R DX       &L/&NX
R T        &NL*&DX
I NXW      int(&W/&DX+0.5)
I NYW      int((&HW+&T)/&DX+0.5)
R YW       &HW+&T
I NFL      &NX*&NY
I NW1      &NFL+1
I NTOT     &NFL+2*&NL*&NYW+&NXW*&NL
R C0       10.0*sqrt(&G*&H)
R K0       1000.0*&C0*&C0/7.0
R XM       -1.0*&T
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
*PART
tank walls (fixed particles)
$#     pid     secid       mid     eosid
         2         1         1         1
*SECTION_SPH
$#   secid      cslh      hmin      hmax    sphini     death     start   sphkern
         1       1.3       0.2       2.0
*MAT_NULL
$#     mid        ro        pc        mu
         1    1000.0       0.0     0.001
*EOS_MURNAGHAN
$#   eosid     gamma        k0
         1       7.0       &K0
$ the water column
*DEFINE_SPH_MESH_BOX
$#    xmin      ymin      zmin      xlen      ylen      zlen
       0.0       0.0       0.0        &L        &H       1.0
$#    ipid        nx        ny        nz
         1       &NX       &NY         1
$ left wall, floor, right wall: NL layers each, the corners in the side walls
*DEFINE_SPH_MESH_BOX
       &XM       &XM       0.0        &T       &YW       1.0
         2       &NL      &NYW         1
*DEFINE_SPH_MESH_BOX
       0.0       &XM       0.0        &W        &T       1.0
         2      &NXW       &NL         1
*DEFINE_SPH_MESH_BOX
        &W       &XM       0.0        &T       &YW       1.0
         2       &NL      &NYW         1
*SET_NODE_LIST_GENERATE
$#     sid
         1
$#   b1beg     b1end
      &NW1     &NTOT
*BOUNDARY_SPC_SET
$#    nsid       cid      dofx      dofy      dofz     dofrx     dofry     dofrz
         1         0         1         1         1         1         1         1
*LOAD_BODY_Y
$#    lcid        sf
         1        &G
*DEFINE_CURVE
$#    lcid      sidr       sfa       sfo
         1
                 0.0                 1.0
               100.0                 1.0
*END
