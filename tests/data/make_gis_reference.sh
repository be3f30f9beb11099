#!/usr/bin/env bash
# Regenerates tests/data/kotka_recipe_26x26.csv, the reference of
# tests/test_host_gis.cpp: the gdal-tools recipe tools/gis/osm_covariates.sh
# (gdal-bin 3.6) on the Kotka extract, window EPSG:32635 x 496200-498280,
# y 6709400-6711480, 26 x 26 cells of 80 m, 2 m masks.
# Columns: i j (cell c = j*26 + i, j north), the recipe's frac_{building,road,
# water,forest,open,urban}.tif, then the exclusive shares of label.tif per cell
# (label 0 unmapped, 1 building, 2 forest, 3 road, 4 water, 5 open, 6 urban),
# block-averaged with gdalwarp -r average from a VRT look-up table per label.
# usage: tests/data/make_gis_reference.sh [RECIPE] [PBF]   (from the repo root)
set -euo pipefail
RECIPE=${1:-tools/gis/osm_covariates.sh}
PBF=${2:-data/maps/kotka_karhula_fi_2019.osm.pbf}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
bash "$RECIPE" "$PBF" 32635 496200 6709400 498280 6711480 26 26 "$T/out" 2 >/dev/null
BOX="496200 6709400 498280 6711480"
cols=()
for c in building road water forest open urban; do
  gdal_translate -q -of XYZ "$T/out/frac_$c.tif" "$T/$c.xyz"; cols+=("$T/$c.xyz")
done
for l in 0 1 3 4 2 5 6; do   # building road water forest open urban order after unmapped
  lut=""; for v in 0 1 2 3 4 5 6; do lut+="$v:$([ $v = $l ] && echo 1 || echo 0),"; done
  gdal_translate -q -of VRT -ot Float32 "$T/out/label.tif" "$T/l$l.vrt"
  sed -i "s#<SourceBand>1</SourceBand>#<SourceBand>1</SourceBand><LUT>${lut%,}</LUT>#; s#SimpleSource#ComplexSource#g" "$T/l$l.vrt"
  gdalwarp -q -r average -te $BOX -ts 26 26 -ot Float32 "$T/l$l.vrt" "$T/l$l.tif"
  gdal_translate -q -of XYZ "$T/l$l.tif" "$T/l$l.xyz"; cols+=("$T/l$l.xyz")
done
{
  echo "# osm_covariates.sh kotka_karhula_fi_2019.osm.pbf 32635 496200 6709400 498280 6711480 26 26 out 2"
  echo "# i j frac_building frac_road frac_water frac_forest frac_open frac_urban" \
       "lab_unmapped lab_building lab_road lab_water lab_forest lab_open lab_urban"
  paste -d' ' "${cols[@]}" | awk '{ r = int((NR-1)/26); i = (NR-1)%26; printf "%d %d", i, 25-r;
    for (k = 3; k <= NF; k += 3) printf " %.6f", $k; printf "\n" }'
} > tests/data/kotka_recipe_26x26.csv
echo "wrote tests/data/kotka_recipe_26x26.csv"
