# A site with contours and no DEM: stage 1 grids the 5 m contours back to a 10 m DEM. Pixels outside
# the contours' convex hull are NODATA, so asc2obj crops to a window well inside it. The same
# crater-flank landslide as maunga-whau (samples/maunga-whau/README.md), on the DEM from contours.
CONTOURS := samples/maunga-whau-contours/contours.gpkg
CONTOUR_ATTR := ELEV
CELL_SIZE := 10
ASC2OBJ_OPTS := --crop 1756100 5916100 1756770 5916510
OBJ2BLK_OPTS := --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10
CUTBLOCKS_OPTS := --source 1756216 5916326 1756244 5916354 --depth 5 --rim-fraction 0.7 --on-top \
  --material rock --material-values 2500,5e9,0.3
RUN_CTL := samples/maunga-whau/run.ctl
DDA_POST_OPTS := --no-png
