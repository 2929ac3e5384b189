# paper-complex shaken by a synthetic earthquake (issue 15 section 2, docs/ground-motion.md): the
# same DEM, blocks and run as paper-complex (pipelines/paper-complex.mk), plus run control
# ground_motion with samples/paper-complex-seismic/record.csv (three components, PGA 0.3 g
# along the slope), which make_record.py makes from a fixed seed. samples/paper-complex-seismic/README.md.
DEM_SRC := samples/paper-complex/dem.asc
ASC2OBJ_OPTS :=
OBJ2BLK_OPTS := --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10
CUTBLOCKS_OPTS := --source 1756237.5 5916285 1756287.5 5916322.5 --depth 29 --rim-fraction 0.7 --layers 3 --on-top \
  --material rock --material-values 2500,5e9,0.3
RUN_CTL := samples/paper-complex-seismic/run.ctl
RECORD := samples/paper-complex-seismic/record.csv

# the record is an input of the run (read through the run control's ground_motion line)
$(OUT)/results.ddr: $(RECORD)
$(RECORD): samples/paper-complex-seismic/make_record.py
	/usr/bin/python3 $< -o $@
