;; Signals: optical telegraph stations on a one-way ring, with one-way spurs branching off
;; it, relay messages to their destination stations.  A station holds one message at a time
;; and keeps its copy of a message it sent until it discards it.  It sends with its shutter
;; closed (not listening) to a successor that is empty and listening (or automatic); a
;; station in fog needs its lamp lit, and the lamp burns out with the sending.  A message
;; only moves towards its destination.  A station that receives a message it cannot pass on
;; (every successor full) closes its shutter.  Written for the sct derived-predicate
;; conformance corpus.
(define (domain signals)
  (:requirements :typing :equality :negative-preconditions :disjunctive-preconditions
                 :existential-preconditions :universal-preconditions
                 :conditional-effects :derived-predicates)
  (:types station message)
  (:predicates
    (link ?s - station ?t - station) (dest ?m - message ?s - station)
    (foggy ?s - station) (automatic ?s - station)
    (at ?m - message ?s - station) (sent ?m - message ?s - station) (delivered ?m - message) (listening ?s - station) (lit ?s - station)
    ;; derived
    (full ?s - station) (leads-to ?s - station ?t - station) (can-send ?s - station ?t - station)
    (congested ?s - station))

  (:derived (full ?s - station)
    (exists (?m - message) (at ?m ?s)))

  ;; transitive closure of 'link'
  (:derived (leads-to ?s - station ?t - station) (link ?s ?t))
  (:derived (leads-to ?s - station ?t - station)
    (exists (?u - station) (and (link ?s ?u) (leads-to ?u ?t))))

  ;; negation of the derived 'full', a disjunction and an implication
  (:derived (can-send ?s - station ?t - station)
    (and (link ?s ?t) (not (full ?t)) (not (listening ?s))
         (or (listening ?t) (automatic ?t))
         (imply (foggy ?s) (lit ?s))))

  ;; every successor is full (a forall over an implication with a derived consequent)
  (:derived (congested ?s - station)
    (forall (?u - station) (imply (link ?s ?u) (full ?u))))

  (:action send
    :parameters (?m - message ?s - station ?t - station)
    :precondition (and (at ?m ?s) (not (sent ?m ?s)) (can-send ?s ?t)
                       (exists (?d - station) (and (dest ?m ?d) (or (= ?t ?d) (leads-to ?t ?d)))))
    :effect (and (sent ?m ?s)
                 (when (dest ?m ?t) (delivered ?m))
                 (when (not (dest ?m ?t)) (at ?m ?t))
                 ;; the receiver closes its shutter when it cannot pass the message on
                 (when (and (not (dest ?m ?t)) (congested ?t)) (not (listening ?t)))
                 (when (foggy ?s) (not (lit ?s)))))

  (:action discard
    :parameters (?m - message ?s - station)
    :precondition (sent ?m ?s)
    :effect (and (not (at ?m ?s)) (not (sent ?m ?s))))

  (:action listen
    :parameters (?s - station)
    :precondition (and (not (listening ?s)) (not (automatic ?s)))
    :effect (listening ?s))

  (:action close-shutter
    :parameters (?s - station)
    :precondition (listening ?s)
    :effect (not (listening ?s)))

  (:action light
    :parameters (?s - station)
    :precondition (and (foggy ?s) (not (lit ?s)))
    :effect (lit ?s))
)
