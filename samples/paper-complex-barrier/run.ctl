# Run control of the paper's complex example with a barrier across its path: samples/paper-complex/run.ctl
# (Table 2) and, at the end, the contacts of the pile and of the barrier (docs/run-control.md).
# Material and joint properties (rho 2500, E 5 GPa, nu 0.3, c 0, phi 15, k = 2e7 kN/m) are in site.blk.
time_step_rule fixed
time_step 2e-4        # s (Table 2)
steps 132000          # Table 2: 26.4 s
gravity -9.8          # m/s^2 along z
dynamic_ratio 1
open_close_limit 6
contact_tolerance 0.25 # m (CTL; the paper gives none): 35x the fastest vertex's 7 mm per step; the
                      # default (0.54 m: 2.5x the 1 % displacement limit) tracks more open contacts, 15 % slower
impact_stiffness on   # fast impacts get stiffer springs than k (docs/departures.md); off = Table 2's k only
solver cg             # inertia dominates the diagonal: block-Jacobi CG, CHOLMOD fallback
output_interval 500   # a frame every 0.1 s
vertices_every 1
# The barrier (docs/obstacles.md): the mass piling up against it drives closed contacts of the
# pile with forces of 1e9-1e10 N, which the paper's k = 2e10 N/m would hold only beyond the
# penetration limit (0.3 x CTL = 7.5 cm; README.md: at k, 7,997 forced steps from t = 12.46 s):
# stiffer springs for the contacts of the pile and of the barrier.
contact rock rock normal_stiffness 2e11
contact rock concrete normal_stiffness 2e11 friction_angle 25
