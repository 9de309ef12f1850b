; Reorganize Room (unseen suite): a robot arm tidies a room.  Household items stand on pieces
; of furniture or on each other; containers (baskets, boxes, bins, ...) stand on furniture and
; hold items once opened.  Nothing is stacked on a container, and containers are not packed.
(define (domain reorganize-room)
  (:requirements :strips :equality)
  (:predicates
    (obj ?o) (item ?o) (container ?c) (furniture ?f) (robot ?r)
    (on-table ?o ?f) (above ?o1 ?o2) (top ?o) (holding ?o ?r) (hand_free ?r)
    (in ?o ?c) (open ?c) (closed ?c))

  (:action pick-up
    :parameters (?o ?f ?r)
    :precondition (and (obj ?o) (furniture ?f) (robot ?r) (on-table ?o ?f) (top ?o) (hand_free ?r))
    :effect (and (holding ?o ?r) (not (on-table ?o ?f)) (not (hand_free ?r))))

  (:action put-down
    :parameters (?o ?f ?r)
    :precondition (and (obj ?o) (furniture ?f) (robot ?r) (holding ?o ?r))
    :effect (and (on-table ?o ?f) (hand_free ?r) (not (holding ?o ?r))))

  (:action stack
    :parameters (?o1 ?o2 ?r)
    :precondition (and (item ?o1) (item ?o2) (robot ?r) (holding ?o1 ?r) (top ?o2) (not (= ?o1 ?o2)))
    :effect (and (above ?o1 ?o2) (hand_free ?r) (not (holding ?o1 ?r)) (not (top ?o2))))

  (:action unstack
    :parameters (?o1 ?o2 ?r)
    :precondition (and (item ?o1) (item ?o2) (robot ?r) (above ?o1 ?o2) (top ?o1) (hand_free ?r))
    :effect (and (holding ?o1 ?r) (top ?o2) (not (above ?o1 ?o2)) (not (hand_free ?r))))

  (:action open
    :parameters (?c ?r)
    :precondition (and (container ?c) (robot ?r) (closed ?c) (hand_free ?r))
    :effect (and (open ?c) (not (closed ?c))))

  (:action close
    :parameters (?c ?r)
    :precondition (and (container ?c) (robot ?r) (open ?c) (hand_free ?r))
    :effect (and (closed ?c) (not (open ?c))))

  (:action pack
    :parameters (?o ?c ?r)
    :precondition (and (item ?o) (container ?c) (robot ?r) (holding ?o ?r) (open ?c))
    :effect (and (in ?o ?c) (hand_free ?r) (not (holding ?o ?r))))

  (:action unpack
    :parameters (?o ?c ?r)
    :precondition (and (item ?o) (container ?c) (robot ?r) (in ?o ?c) (open ?c) (hand_free ?r))
    :effect (and (holding ?o ?r) (not (in ?o ?c)) (not (hand_free ?r)))))
