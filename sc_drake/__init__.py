"""sc_drake: blended shared control of a hydraulic excavator on Drake.

Subgoal identification (MCV, BNPC), dynamic sigmoid control blending with the operator's
effective magnitude, and online subgoal adjustment (AEHR/HSTF/SWAI), after Jin & Pagilla,
"Shared Control With Efficient Subgoal Identification and Adjustment for Human-Robot
Collaborative Tasks".
"""

__version__ = "0.1.0"
