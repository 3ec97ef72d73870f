# demo: the main job (sc-drake demo). A practised skilled demonstration (seed 11, 3 cycles)
# on a fresh trench, subgoals identified from it, then the novice novice:1 (seed 7) for 9
# cycles in each of manual, bsc and bsc_sa under the paper preset. Everything else has its
# default value (sc-drake demo --dump-scenario FILE writes every value).
name: demo
shared_control:
  preset: paper
operator:
  spec: novice:1
  seed: 7
  cycles: 9
demonstrator:
  spec: skilled_practice
  seed: 11
  cycles: 3
