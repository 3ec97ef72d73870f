# demo: the scenario of the main job (sc-drake demo) under the paper preset; the demo's run
# document, diagrams/runs/demo.yaml, names it and says who operates. Everything else has its
# default value (sc-drake demo --dump-scenario FILE writes every value).
name: demo
shared_control:
  preset: paper
