; Blocksworld in the predicate vocabulary of the Self-CriTeach paper (one robot arm, one table).
; (top ?b): nothing stands on ?b (a held block stays top); (above ?b1 ?b2): ?b1 stands on ?b2.
; Unlike the LLM-written example in the paper's appendix, stack refuses ?b1 = ?b2.
(define (domain blocksworld)
  (:requirements :strips :equality)
  (:predicates
    (obj ?b) (robot ?r) (table ?t)
    (on-table ?b ?t) (holding ?b ?r) (hand_free ?r) (top ?b) (above ?b1 ?b2))

  (:action pick-up
    :parameters (?b ?t ?r)
    :precondition (and (obj ?b) (table ?t) (robot ?r) (on-table ?b ?t) (top ?b) (hand_free ?r))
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
    :effect (and (holding ?b1 ?r) (top ?b2) (not (above ?b1 ?b2)) (not (hand_free ?r)))))
