# Maunga Whau (Mt Eden, Auckland): the real 10 m DEM, to the BLK (terrain only).
DEM_SRC := samples/maunga-whau/dem.asc
ASC2OBJ_OPTS :=
