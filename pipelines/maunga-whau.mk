# Maunga Whau (Mt Eden, Auckland): the real 10 m DEM, and a landslide on the crater's inner west
# flank (samples/maunga-whau/README.md): a 30 m x 30 m mass, 5 m thick at the centre and 3.5 m at
# the rim, standing on the 31 degree flank, in 9 blocks; Table 2's rock and joints (phi 15 deg).
DEM_SRC := samples/maunga-whau/dem.asc
ASC2OBJ_OPTS :=
OBJ2BLK_OPTS := --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10
CUTBLOCKS_OPTS := --source 1756216 5916326 1756244 5916354 --depth 5 --rim-fraction 0.7 --on-top \
  --material rock --material-values 2500,5e9,0.3
RUN_CTL := samples/maunga-whau/run.ctl
# Pictures (png/) take matplotlib ~15 s more: drop --no-png to get them.
DDA_POST_OPTS := --no-png
