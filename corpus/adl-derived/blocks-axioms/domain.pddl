;; Blocks with axioms: a blocksworld in which 'clear', 'holding-nothing' and the transitive
;; 'above' are derived, not kept up by the actions ('clear': nothing above, 'holding-nothing':
;; every block above the table).  Fragile blocks carry at most one block:
;; nothing may be stacked on a block that stands above a fragile one.  Goals are stated with
;; 'above'.  Written for the sct derived-predicate conformance corpus.
(define (domain blocks-axioms)
  (:requirements :typing :equality :negative-preconditions :existential-preconditions
                 :universal-preconditions :derived-predicates)
  (:types block surface - place)
  (:constants table - surface)
  (:predicates
    (on ?x - block ?y - place) (holding ?x - block) (fragile ?x - block)
    ;; derived
    (clear ?x - block) (holding-nothing) (above ?x - block ?y - place) (tower-top ?x - block))

  ;; transitive closure of 'on' (recursive)
  (:derived (above ?x - block ?y - place) (on ?x ?y))
  (:derived (above ?x - block ?y - place)
    (exists (?z - block) (and (on ?x ?z) (above ?z ?y))))

  ;; nothing is above it and it is not in the hand (negation of the derived 'above')
  (:derived (clear ?x - block)
    (and (not (holding ?x)) (not (exists (?y - block) (above ?y ?x)))))

  ;; every block stands in a tower on the table (a forall over the derived 'above')
  (:derived (holding-nothing)
    (forall (?x - block) (above ?x table)))

  ;; the clear top of a tower of at least two blocks
  (:derived (tower-top ?x - block)
    (and (clear ?x) (exists (?y - block) (above ?x ?y))))

  (:action pick-up
    :parameters (?x - block ?y - place)
    :precondition (and (holding-nothing) (clear ?x) (on ?x ?y))
    :effect (and (holding ?x) (not (on ?x ?y))))

  (:action put-on
    :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y) (not (= ?x ?y))
                       (not (exists (?f - block) (and (fragile ?f) (above ?y ?f)))))
    :effect (and (on ?x ?y) (not (holding ?x))))

  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (on ?x table) (not (holding ?x))))
)
