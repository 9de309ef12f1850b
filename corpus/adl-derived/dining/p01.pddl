(define (problem dining-p01)
  (:domain dining)
  (:objects
    p1 p2 p3 - phil
    f1 f2 f3 - fork)
  (:init
    (left-fork p1 f1)
    (right-fork p1 f2)
    (neighbours p1 p2)
    (neighbours p1 p3)
    (thinking p1)
    (left-fork p2 f2)
    (right-fork p2 f3)
    (neighbours p2 p3)
    (neighbours p2 p1)
    (thinking p2)
    (left-fork p3 f3)
    (right-fork p3 f1)
    (neighbours p3 p1)
    (neighbours p3 p2)
    (thinking p3))
  (:goal
    (and (deadlock) (forall (?p - phil) (ate ?p)) (exists (?p - phil) (woken ?p)))))
