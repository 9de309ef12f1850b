; Machine Parts Assembly (unseen suite): machining parts lie in piles on factory furniture; the
; robot mounts a base part on an assembly station and assembles the other parts onto it, one on
; top of the other, in the required order.  Installed parts are fixed: nothing picks them again.
(define (domain machine-parts-assembly)
  (:requirements :strips :equality)
  (:predicates
    (part ?p) (furniture ?f) (station ?f) (robot ?r)
    (on-table ?p ?f) (above ?p1 ?p2) (top ?p) (holding ?p ?r) (hand_free ?r)
    (mounted ?p ?f) (assembled ?p1 ?p2) (installed ?p))

  (:action pick-up
    :parameters (?p ?f ?r)
    :precondition (and (part ?p) (furniture ?f) (robot ?r) (on-table ?p ?f) (top ?p) (hand_free ?r))
    :effect (and (holding ?p ?r) (not (on-table ?p ?f)) (not (hand_free ?r))))

  (:action put-down
    :parameters (?p ?f ?r)
    :precondition (and (part ?p) (furniture ?f) (robot ?r) (holding ?p ?r))
    :effect (and (on-table ?p ?f) (hand_free ?r) (not (holding ?p ?r))))

  (:action stack
    :parameters (?p1 ?p2 ?r)
    :precondition (and (part ?p1) (part ?p2) (robot ?r) (holding ?p1 ?r) (top ?p2) (not (= ?p1 ?p2)))
    :effect (and (above ?p1 ?p2) (hand_free ?r) (not (holding ?p1 ?r)) (not (top ?p2))))

  (:action unstack
    :parameters (?p1 ?p2 ?r)
    :precondition (and (part ?p1) (part ?p2) (robot ?r) (above ?p1 ?p2) (top ?p1) (hand_free ?r))
    :effect (and (holding ?p1 ?r) (top ?p2) (not (above ?p1 ?p2)) (not (hand_free ?r))))

  (:action mount
    :parameters (?p ?f ?r)
    :precondition (and (part ?p) (station ?f) (robot ?r) (holding ?p ?r))
    :effect (and (mounted ?p ?f) (installed ?p) (hand_free ?r) (not (holding ?p ?r))))

  (:action assemble
    :parameters (?p1 ?p2 ?r)
    :precondition (and (part ?p1) (part ?p2) (robot ?r) (holding ?p1 ?r) (installed ?p2) (top ?p2)
                       (not (= ?p1 ?p2)))
    :effect (and (assembled ?p1 ?p2) (installed ?p1) (hand_free ?r) (not (holding ?p1 ?r))
                 (not (top ?p2)))))
