# Run control of the Maunga Whau crater-flank landslide (samples/maunga-whau/README.md),
# docs/run-control.md. Materials and contact (rho 2500, E 5 GPa, nu 0.3, c 0, phi 15, k 2e7 kN/m)
# are in site.blk (pipelines/maunga-whau.mk).
time_step_rule fixed
time_step 5e-4        # s
steps 16000           # 8 s
gravity -9.8          # m/s^2 along z
dynamic_ratio 1
open_close_limit 6
solver cg
output_interval 400   # a frame every 0.2 s
vertices_every 1
