# paper-complex's source area cut the way a geologist describes a landslide (issue 17,
# docs/cutblocks.md): the same DEM and source rectangle as paper-complex, the mass dug out down to
# a slip-surface raster delivered in another CRS (slip.asc: UTM zone 60S, 5 m pixels, warped to the
# DEM's NZTM2000), cut by two joint sets (joints.txt) into convex-sided blocks, slivers below 50 m3
# merged. Table 2's materials and joints. samples/paper-complex-jointed/README.md.
DEM_SRC := samples/paper-complex/dem.asc
ASC2OBJ_OPTS :=
OBJ2BLK_OPTS := --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10
CUTBLOCKS_OPTS := --source 1756237.5 5916285 1756287.5 5916322.5 \
  --slip-raster samples/paper-complex-jointed/slip.asc --joint-file samples/paper-complex-jointed/joints.txt \
  --min-volume 50 --material rock --material-values 2500,5e9,0.3
RUN_CTL := samples/paper-complex-jointed/run.ctl
