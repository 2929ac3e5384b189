# A site with contours and no DEM: stage 1 grids the 5 m contours back to a 10 m DEM. Pixels outside
# the contours' convex hull are NODATA, so asc2obj crops to a window well inside it.
CONTOURS := samples/maunga-whau-contours/contours.gpkg
CONTOUR_ATTR := ELEV
CELL_SIZE := 10
ASC2OBJ_OPTS := --crop 1756100 5916100 1756770 5916510
