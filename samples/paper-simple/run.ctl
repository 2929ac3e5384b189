# Run control of the paper's simple model test (Table 1), docs/run-control.md.
# Material and joint properties (rho 2000, E 1 GPa, nu 0.3, c 0, phi 10, k = 1e6 kN/m) are in site.blk:
#   asc2obj dem.asc terrain.obj --origin zero
#   obj2blk terrain.obj --blocks blocks.obj --default-material 2000,1e9,0.3 --friction-angle 10 \
#           --cohesion 0 --normal-stiffness 1e9 -o site.blk
#   dda-run site.blk run.ctl -o results.ddr
time_step_rule fixed
time_step 5e-4        # s (Table 1)
steps 5600            # Table 1: 2.8 s
gravity -9.8          # m/s^2 along z (Table 1)
dynamic_ratio 1       # fully dynamic
open_close_limit 6
output_interval 20    # a frame every 0.01 s
off_terrain continue  # the cube leaves the OBT over its south edge at about 2 s (README); follow it to 2.8 s
vertices_every 1
