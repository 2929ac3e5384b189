#!/bin/sh
# How dem.asc was made (kept for provenance; the pipeline uses the committed dem.asc):
# a window of about 650 m x 390 m of the Maunga Whau DEM (samples/maunga-whau), from the crater
# rim down the eastern flank, resampled (cubic) to 25/3 m cells so that the 36 landslide blocks
# are 6 x 6 cells of 8.33 m (50 m x 50 m), with the relief above 95 m exaggerated 3 times so that
# the flank is steep enough for a landslide with a 15 degree friction angle to run out, as in the
# paper's example (section 5.2). Needs gdal-bin and python3-gdal.
set -eu
cd "$(dirname "$0")"
tmp=$(mktemp -d)
gdalwarp -q -s_srs ../maunga-whau/dem.prj -t_srs ../maunga-whau/dem.prj -r cubic \
  -te 1756195.8333 5916105.8333 1756854.1667 5916505.8333 -tr 8.333333333333334 8.333333333333334 \
  ../maunga-whau/dem.asc "$tmp/crop.tif"
gdal_calc.py --quiet -A "$tmp/crop.tif" --outfile="$tmp/exag.tif" --calc="95 + 3 * (A - 95)" \
  --type=Float32 --NoDataValue=-9999
gdal_translate -q -of AAIGrid -co DECIMAL_PRECISION=2 "$tmp/exag.tif" dem.asc
rm -f dem.asc.aux.xml dem.prj
cp ../maunga-whau/dem.prj dem.prj
rm -rf "$tmp"
