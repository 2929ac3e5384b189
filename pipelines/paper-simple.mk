# The paper's simple model test (section 5.1, Table 1): the 4 x 5 cell OBT of Fig. 4-5 and the
# 1 m cube of Fig. 7. Table 1: rho 2000 kg/m3, E 1 GPa, nu 0.3, c 0, phi 10 deg, k 1e6 kN/m.
DEM_SRC := samples/paper-simple/dem.asc
ASC2OBJ_OPTS := --base-depth 1
BLOCKS := samples/paper-simple/blocks.obj
OBJ2BLK_OPTS := --default-material 2000,1e9,0.3 --friction-angle 10 --cohesion 0 --normal-stiffness 1e9
RUN_CTL := samples/paper-simple/run.ctl
