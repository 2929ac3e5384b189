# The paper's complex example (section 5.2, Table 2): a slope built to match the paper's description
# (650 m long, 390 m wide: a 28 degree upper slope curving to a flat foot and a slight counter-slope,
# a shallow lateral valley, Maunga Whau relief texture; samples/paper-complex/README.md, make_dem.py).
# 36 landslide blocks placed on the terrain near the top, as the paper places its blocks on the OBT:
# the paper's mass shape, 4 x 3 cells of 12.5 m (50 m x 37.5 m) in 3 stacked layers, 29 m thick at
# the centre and 70 % of that at the rim (23.4 m on average): 43,953 m3 (the paper: 50 m x 40 m x
# 22 m, 36 blocks, about 44,000 m3).
# Table 2: rho 2500, E 5 GPa, nu 0.3, c 0, phi 15 deg, k 2e7 kN/m, dt 2e-4 s, 132,000 steps.
DEM_SRC := samples/paper-complex/dem.asc
ASC2OBJ_OPTS :=
OBJ2BLK_OPTS := --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10
CUTBLOCKS_OPTS := --source 1756237.5 5916285 1756287.5 5916322.5 --depth 29 --rim-fraction 0.7 --layers 3 --on-top \
  --material rock --material-values 2500,5e9,0.3
RUN_CTL := samples/paper-complex/run.ctl
