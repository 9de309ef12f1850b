;; Power: a distribution network after a fault.  Sources feed lines through breakers; lines
;; are joined by switches.  Power flows from a source through a closed breaker and on through
;; closed switches.  Faulty lines must end up isolated and every healthy line fed.  Closing a
;; breaker onto a line that reaches a fault trips it; a switch may not be closed if that would
;; feed a fault.  Written for the sct derived-predicate conformance corpus.
(define (domain power)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions
                 :existential-preconditions :universal-preconditions
                 :conditional-effects :derived-predicates)
  (:types source line device - object
          breaker switch - device)
  (:predicates
    (breaker-of ?b - breaker ?s - source ?l - line) (switch-of ?w - switch ?a - line ?b - line)
    (faulty ?l - line) (closed ?d - device) (tripped ?b - breaker)
    ;; derived
    (joined ?a - line ?b - line) (fed ?l - line) (reaches-fault ?l - line) (dark ?l - line))

  ;; two lines joined by a closed switch, in either direction
  (:derived (joined ?a - line ?b - line)
    (exists (?w - switch) (and (closed ?w) (or (switch-of ?w ?a ?b) (switch-of ?w ?b ?a)))))

  ;; fed: straight from a source through a closed breaker, or from a fed line (recursive)
  (:derived (fed ?l - line)
    (exists (?b - breaker ?s - source) (and (breaker-of ?b ?s ?l) (closed ?b))))
  (:derived (fed ?l - line)
    (exists (?k - line) (and (joined ?k ?l) (fed ?k))))

  ;; connected through closed switches to a faulty line (recursive)
  (:derived (reaches-fault ?l - line) (faulty ?l))
  (:derived (reaches-fault ?l - line)
    (exists (?k - line) (and (joined ?l ?k) (reaches-fault ?k))))

  ;; a healthy line without power (negation of the derived 'fed')
  (:derived (dark ?l - line) (and (not (faulty ?l)) (not (fed ?l))))

  (:action open
    :parameters (?d - device)
    :precondition (closed ?d)
    :effect (not (closed ?d)))

  (:action close-switch
    :parameters (?w - switch ?a - line ?b - line)
    :precondition (and (switch-of ?w ?a ?b) (not (closed ?w))
                       (imply (fed ?a) (not (reaches-fault ?b)))
                       (imply (fed ?b) (not (reaches-fault ?a))))
    :effect (closed ?w))

  ;; onto a line that reaches a fault the breaker trips instead of closing
  (:action close-breaker
    :parameters (?b - breaker ?s - source ?l - line)
    :precondition (and (breaker-of ?b ?s ?l) (not (closed ?b)) (not (tripped ?b)))
    :effect (and (when (not (reaches-fault ?l)) (closed ?b))
                 (when (reaches-fault ?l) (tripped ?b))))

  ;; a tripped breaker is reset once its line no longer reaches a fault and is dark
  (:action reset
    :parameters (?b - breaker)
    :precondition (and (tripped ?b)
                       (exists (?s - source ?l - line)
                         (and (breaker-of ?b ?s ?l) (dark ?l) (not (reaches-fault ?l)))))
    :effect (not (tripped ?b)))
)
