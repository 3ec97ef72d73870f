# sc_drake run: the main job (sc-drake demo). A practised skilled demonstration (seed 11, 3
# cycles) on a fresh trench, subgoals identified from it, then the novice novice:1 (seed 7)
# for 9 cycles in each of manual, bsc and bsc_sa, in the shipped demo scenario (the paper
# preset). sc-drake demo --dump-run FILE writes every value, the scenario inline.
scenario: demo
operator:
  spec: novice:1
  seed: 7
  cycles: 9
demonstrator:
  spec: skilled_practice
  seed: 11
  cycles: 3
