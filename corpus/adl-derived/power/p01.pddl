(define (problem power-p01)
  (:domain power)
  (:objects
    s1 s2 - source
    cb1 cb2 - breaker
    w1-1 w1-2 w2-1 w2-2 t1 - switch
    l1-1 l1-2 l1-3 l2-1 l2-2 l2-3 - line)
  (:init
    (breaker-of cb1 s1 l1-1)
    (closed cb1)
    (breaker-of cb2 s2 l2-1)
    (tripped cb2)
    (switch-of w1-1 l1-1 l1-2)
    (closed w1-1)
    (switch-of w1-2 l1-2 l1-3)
    (closed w1-2)
    (switch-of w2-1 l2-1 l2-2)
    (closed w2-1)
    (switch-of w2-2 l2-2 l2-3)
    (closed w2-2)
    (switch-of t1 l1-2 l2-1)
    (faulty l2-3))
  (:goal
    (and (forall (?l - line) (imply (not (faulty ?l)) (fed ?l)))
         (not (exists (?l - line) (and (faulty ?l) (fed ?l)))))))
