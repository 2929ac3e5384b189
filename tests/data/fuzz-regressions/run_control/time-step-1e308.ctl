time_step 1e308
steps 10
