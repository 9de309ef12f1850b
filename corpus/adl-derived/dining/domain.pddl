;; Dining: philosophers around a table, one fork between each pair of neighbours.  A
;; philosopher takes the left fork, then the right one, eats, and puts both down.  The task
;; is a protocol check: drive the table into a deadlock after every philosopher has eaten
;; once, and after someone put forks down while a neighbour was blocked waiting for them.
;; Written for the sct derived-predicate conformance corpus.
(define (domain dining)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions
                 :existential-preconditions :universal-preconditions
                 :conditional-effects :derived-predicates)
  (:types phil fork)
  (:predicates
    (left-fork ?p - phil ?f - fork) (right-fork ?p - phil ?f - fork) (neighbours ?p - phil ?q - phil)
    (thinking ?p - phil) (has-left ?p - phil) (eating ?p - phil) (holds ?p - phil ?f - fork)
    (ate ?p - phil) (woken ?p - phil)
    ;; derived
    (free ?f - fork) (blocked ?p - phil) (deadlock))

  ;; stratum 0: a fork nobody holds
  (:derived (free ?f - fork)
    (not (exists (?p - phil) (holds ?p ?f))))

  ;; stratum 1: the fork a philosopher needs next is not free (negation of the derived 'free')
  (:derived (blocked ?p - phil)
    (or (and (thinking ?p) (exists (?f - fork) (and (left-fork ?p ?f) (not (free ?f)))))
        (and (has-left ?p) (exists (?f - fork) (and (right-fork ?p ?f) (not (free ?f)))))))

  ;; stratum 2: nobody can move (a forall over the derived 'blocked')
  (:derived (deadlock)
    (forall (?p - phil) (blocked ?p)))

  (:action take-left
    :parameters (?p - phil ?f - fork)
    :precondition (and (thinking ?p) (left-fork ?p ?f) (free ?f))
    :effect (and (not (thinking ?p)) (has-left ?p) (holds ?p ?f)))

  (:action take-right
    :parameters (?p - phil ?f - fork)
    :precondition (and (has-left ?p) (right-fork ?p ?f) (free ?f) (not (deadlock)))
    :effect (and (not (has-left ?p)) (eating ?p) (holds ?p ?f)))

  (:action put-down
    :parameters (?p - phil)
    :precondition (eating ?p)
    :effect (and (not (eating ?p)) (thinking ?p) (ate ?p)
                 (forall (?f - fork) (when (holds ?p ?f) (not (holds ?p ?f))))
                 ;; a neighbour blocked (before this step) on a fork being put down is woken
                 (forall (?q - phil) (when (and (neighbours ?p ?q) (blocked ?q)) (woken ?q)))))
)
