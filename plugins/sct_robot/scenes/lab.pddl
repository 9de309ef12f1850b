; The Lab task of the paper's robot experiment (prepare-experiment; the paper gives no Lab
; domain): set up the thermometer and the water bath on the bench and stand the beaker in the
; bath.  8 steps (optimal: two moves and a set-up for two pieces, one move for the beaker).
(define (problem lab)
  (:domain prepare-experiment)
  (:objects robot shelf bench water_bath beaker thermometer)
  (:init
    (robot robot) (hand_free robot) (furniture shelf) (furniture bench) (platform bench)
    (equipment water_bath) (equipment beaker) (equipment thermometer)
    (on-table water_bath shelf) (above thermometer water_bath) (on-table beaker shelf)
    (top thermometer) (top beaker))
  (:goal (and (ready thermometer) (ready water_bath) (above beaker water_bath) (on-table thermometer bench))))
