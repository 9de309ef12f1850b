; Tabletop: the paper's real-robot domain (perception prompt, .tex 1428-1447).  Objects stand on a
; table, on each other, beside each other, or in a drawer (the paper's goal says `above drawer`);
; the drawer opens and closes.  Our effects, documented: `align` places the held object on the
; table beside one that has nothing beside it; an object beside another (either one) is taken
; away with `unalign` before it moves again, so each object has at most one neighbour and
; `nothing_beside` stays true to the scene.
(define (domain tabletop)
  (:requirements :strips :equality)
  (:predicates
    (obj ?o) (table ?t) (container ?c) (robot ?r)
    (on-table ?o ?t) (above ?o1 ?o2) (top ?o) (holding ?o ?r) (hand_free ?r)
    (beside ?o1 ?o2) (nothing_beside ?o) (open ?c) (closed ?c))

  (:action pick-up
    :parameters (?b ?t ?r)
    :precondition (and (obj ?b) (table ?t) (robot ?r) (on-table ?b ?t) (top ?b) (nothing_beside ?b) (hand_free ?r))
    :effect (and (holding ?b ?r) (not (on-table ?b ?t)) (not (hand_free ?r))))

  (:action put-down
    :parameters (?b ?t ?r)
    :precondition (and (obj ?b) (table ?t) (robot ?r) (holding ?b ?r))
    :effect (and (on-table ?b ?t) (hand_free ?r) (not (holding ?b ?r))))

  (:action stack
    :parameters (?b1 ?b2 ?r)
    :precondition (and (obj ?b1) (obj ?b2) (robot ?r) (holding ?b1 ?r) (top ?b2) (not (= ?b1 ?b2)))
    :effect (and (above ?b1 ?b2) (hand_free ?r) (not (holding ?b1 ?r)) (not (top ?b2))))

  (:action unstack
    :parameters (?b1 ?b2 ?r)
    :precondition (and (obj ?b1) (obj ?b2) (robot ?r) (above ?b1 ?b2) (top ?b1) (hand_free ?r))
    :effect (and (holding ?b1 ?r) (top ?b2) (not (above ?b1 ?b2)) (not (hand_free ?r))))

  (:action align
    :parameters (?b1 ?b2 ?t ?r)
    :precondition (and (obj ?b1) (obj ?b2) (table ?t) (robot ?r) (holding ?b1 ?r) (on-table ?b2 ?t)
                       (nothing_beside ?b2) (not (= ?b1 ?b2)))
    :effect (and (on-table ?b1 ?t) (beside ?b1 ?b2) (hand_free ?r) (not (holding ?b1 ?r))
                 (not (nothing_beside ?b1)) (not (nothing_beside ?b2))))

  (:action unalign
    :parameters (?b1 ?b2 ?t ?r)
    :precondition (and (obj ?b1) (obj ?b2) (table ?t) (robot ?r) (beside ?b1 ?b2) (on-table ?b1 ?t)
                       (top ?b1) (hand_free ?r))
    :effect (and (holding ?b1 ?r) (nothing_beside ?b1) (nothing_beside ?b2) (not (beside ?b1 ?b2))
                 (not (on-table ?b1 ?t)) (not (hand_free ?r))))

  (:action put-in
    :parameters (?b ?c ?r)
    :precondition (and (obj ?b) (container ?c) (robot ?r) (holding ?b ?r) (open ?c))
    :effect (and (above ?b ?c) (hand_free ?r) (not (holding ?b ?r))))

  (:action take-out
    :parameters (?b ?c ?r)
    :precondition (and (obj ?b) (container ?c) (robot ?r) (above ?b ?c) (top ?b) (open ?c) (hand_free ?r))
    :effect (and (holding ?b ?r) (not (above ?b ?c)) (not (hand_free ?r))))

  (:action open
    :parameters (?c ?r)
    :precondition (and (container ?c) (robot ?r) (closed ?c) (hand_free ?r))
    :effect (and (open ?c) (not (closed ?c))))

  (:action close
    :parameters (?c ?r)
    :precondition (and (container ?c) (robot ?r) (open ?c) (hand_free ?r))
    :effect (and (closed ?c) (not (open ?c)))))
