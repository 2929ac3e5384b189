# The paper's complex example (section 5.2, Table 2) on real relief: a 650 m x 390 m window of the
# Maunga Whau DEM (relief x3, samples/paper-complex/README.md), 36 landslide blocks placed on the
# terrain near the top of the eastern flank, as the paper places its blocks on the OBT (6 x 6 cells
# of 8.33 m, 25 m thick at the centre, 12.5 m at the rim; about 43,300 m3).
# Table 2: rho 2500, E 5 GPa, nu 0.3, c 0, phi 15 deg, k 2e7 kN/m, dt 2e-4 s, 132,000 steps.
DEM_SRC := samples/paper-complex/dem.asc
ASC2OBJ_OPTS :=
OBJ2BLK_OPTS := --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10
CUTBLOCKS_OPTS := --source 1756420 5916255 1756470 5916305 --depth 25 --rim-fraction 0.5 --on-top \
  --material rock --material-values 2500,5e9,0.3
RUN_CTL := samples/paper-complex/run.ctl
