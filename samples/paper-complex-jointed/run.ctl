# Run control of paper-complex-jointed (docs/run-control.md): Table 2's time step and springs, as
# samples/paper-complex/run.ctl; 30 s (the mass starts on a 20 degree slip surface, not on the
# 28 degree ground, and is slower to leave its scar). Materials and joints are in site.blk.
time_step_rule fixed
time_step 2e-4        # s (Table 2)
steps 150000          # 30 s
gravity -9.8          # m/s^2 along z
dynamic_ratio 1
open_close_limit 6
contact_tolerance 0.25 # m, as paper-complex
impact_stiffness on
solver cg
output_interval 500   # a frame every 0.1 s
vertices_every 1
