# manual: the operator's command drives the valves directly (u_b = u_h).
# The machine's values are listed; everything else has its default value
# (sc-drake simulate --dump-scenario FILE writes every value).
name: manual
mode: manual
control_period: 0.02
plant:
  time_step: 0.01
  initial_q: [0.0, 0.35, 1.45, 1.2]
  gravity_compensation: true
hydraulics:
  rated_rates: [1.0, 0.45, 1.0, 1.0]
  dead_band: [0.1, 0.1, 0.1, 0.1]
  spool_tau: 0.05
  pump_share: 0.6
  period: 0.02
shared_control:
  preset: paper
