; The Room task of the paper's robot experiment (its goal, .tex 1443): the cups go into the drawer
; as one tower, the boxes and the mouse beside them; the drawer starts closed and the red box
; stands beside the green one.  13 steps (optimal: one open, a lift and a place per object).
(define (problem room)
  (:domain tabletop)
  (:objects robot table drawer mouse pink_cup grey_cup white_cup green_box red_box)
  (:init
    (robot robot) (table table) (container drawer) (hand_free robot) (closed drawer)
    (obj mouse) (obj pink_cup) (obj grey_cup) (obj white_cup) (obj green_box) (obj red_box)
    (on-table mouse table) (on-table pink_cup table) (on-table grey_cup table) (on-table white_cup table)
    (on-table green_box table) (on-table red_box table) (beside red_box green_box)
    (top mouse) (top pink_cup) (top grey_cup) (top white_cup) (top green_box) (top red_box)
    (nothing_beside mouse) (nothing_beside pink_cup) (nothing_beside grey_cup) (nothing_beside white_cup))
  (:goal (and (hand_free robot)
    (above mouse drawer) (top mouse) (above pink_cup drawer) (above grey_cup pink_cup)
    (above white_cup grey_cup) (top white_cup) (above green_box drawer) (top green_box)
    (above red_box drawer) (top red_box))))
