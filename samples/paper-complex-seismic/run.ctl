# Run control of paper-complex under ground motion (docs/ground-motion.md): samples/paper-complex's
# run (Table 2) with the synthetic three-component record record.csv (make_record.py) at a peak
# ground acceleration of 0.3 g along x (the slope faces east), 0.24 g along y, 0.15 g vertical,
# from t = 0 for 20 s. Material and joint properties are in site.blk.
time_step_rule fixed
time_step 2e-4        # s (Table 2)
steps 132000          # 26.4 s, as paper-complex
gravity -9.8          # m/s^2 along z
dynamic_ratio 1
open_close_limit 6
contact_tolerance 0.25 # m, as paper-complex
impact_stiffness on
solver cg
output_interval 500   # a frame every 0.1 s
vertices_every 1
ground_motion record.csv units g scale 0.3
