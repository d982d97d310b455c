# The simulation in lock-step with every commanding source (simulation/service/README.md): a
# period at t runs once locomotion has answered its joint states, attention's neck the ToF frames
# up to t - 0.1 s and the LRF tilt its grid up to t - 0.05 s; their goals are applied at those
# delays, so that a run is reproducible. The stack file passes the scenario and the result file.
mode: lockstep
lockstep.sources: locomotion, attention@0.1, lrf@0.05
lockstep.timeout: 0.25
lockstep.startup_timeout: 30
tof_rate: 15
exit_on_end: true
progress_every: 10
