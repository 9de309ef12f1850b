; Prepare Experiment (unseen suite): laboratory equipment is stored in piles on lab furniture;
; the robot retrieves the equipment an experiment needs, places each piece on the experiment
; platform with nothing on it, and sets it up there.
(define (domain prepare-experiment)
  (:requirements :strips :equality)
  (:predicates
    (equipment ?e) (furniture ?f) (platform ?f) (robot ?r)
    (on-table ?e ?f) (above ?e1 ?e2) (top ?e) (holding ?e ?r) (hand_free ?r) (ready ?e))

  (:action pick-up
    :parameters (?e ?f ?r)
    :precondition (and (equipment ?e) (furniture ?f) (robot ?r) (on-table ?e ?f) (top ?e) (hand_free ?r))
    :effect (and (holding ?e ?r) (not (on-table ?e ?f)) (not (hand_free ?r))))

  (:action put-down
    :parameters (?e ?f ?r)
    :precondition (and (equipment ?e) (furniture ?f) (robot ?r) (holding ?e ?r))
    :effect (and (on-table ?e ?f) (hand_free ?r) (not (holding ?e ?r))))

  (:action stack
    :parameters (?e1 ?e2 ?r)
    :precondition (and (equipment ?e1) (equipment ?e2) (robot ?r) (holding ?e1 ?r) (top ?e2) (not (= ?e1 ?e2)))
    :effect (and (above ?e1 ?e2) (hand_free ?r) (not (holding ?e1 ?r)) (not (top ?e2))))

  (:action unstack
    :parameters (?e1 ?e2 ?r)
    :precondition (and (equipment ?e1) (equipment ?e2) (robot ?r) (above ?e1 ?e2) (top ?e1) (hand_free ?r))
    :effect (and (holding ?e1 ?r) (top ?e2) (not (above ?e1 ?e2)) (not (hand_free ?r))))

  (:action set-up
    :parameters (?e ?f ?r)
    :precondition (and (equipment ?e) (platform ?f) (robot ?r) (on-table ?e ?f) (top ?e) (hand_free ?r))
    :effect (and (ready ?e))))
