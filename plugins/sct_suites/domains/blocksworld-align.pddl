; Blocksworld Align: the paper's LLM-generated example domain (appendix "Example LLM-generated
; PDDL Domain") with its rotate action: while the robot holds ?b1 it can align ?b1 with a block
; ?b2 standing on the table.  One repair: stack refuses ?b1 = ?b2 (the appendix version lets a
; held block be stacked on itself).
(define (domain blocksworld-align)
  (:requirements :strips :equality)
  (:predicates
    (obj ?b1) (on-table ?b1 ?t1) (holding ?b1 ?r1) (hand_free ?r1) (top ?b2) (above ?b1 ?b2)
    (robot ?r1) (table ?t1) (aligned ?b1 ?b2))

  (:action pick-up
    :parameters (?b1 ?t1 ?r1)
    :precondition (and (obj ?b1) (robot ?r1) (on-table ?b1 ?t1) (top ?b1) (hand_free ?r1) (table ?t1))
    :effect (and (not (hand_free ?r1)) (not (on-table ?b1 ?t1)) (holding ?b1 ?r1)))

  (:action stack
    :parameters (?b1 ?b2 ?r1)
    :precondition (and (obj ?b1) (top ?b1) (holding ?b1 ?r1) (robot ?r1) (top ?b2) (obj ?b2) (not (= ?b1 ?b2)))
    :effect (and (above ?b1 ?b2) (hand_free ?r1) (not (top ?b2)) (not (holding ?b1 ?r1))))

  (:action unstack
    :parameters (?b1 ?b2 ?r1)
    :precondition (and (obj ?b1) (robot ?r1) (top ?b1) (above ?b1 ?b2) (hand_free ?r1) (obj ?b2))
    :effect (and (not (hand_free ?r1)) (not (above ?b1 ?b2)) (top ?b2) (holding ?b1 ?r1)))

  (:action put-down
    :parameters (?b1 ?t1 ?r1)
    :precondition (and (obj ?b1) (holding ?b1 ?r1) (top ?b1) (robot ?r1) (table ?t1))
    :effect (and (hand_free ?r1) (not (holding ?b1 ?r1)) (on-table ?b1 ?t1)))

  (:action rotate
    :parameters (?b1 ?b2 ?t1 ?r1)
    :precondition (and (table ?t1) (robot ?r1) (obj ?b2) (obj ?b1) (on-table ?b2 ?t1) (holding ?b1 ?r1))
    :effect (and (aligned ?b1 ?b2))))
