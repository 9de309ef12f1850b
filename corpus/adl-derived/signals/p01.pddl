(define (problem signals-p01)
  (:domain signals)
  (:objects
    r1 r2 r3 r4 s1-1 - station
    m1 m2 - message)
  (:init
    (link r1 r2)
    (link r2 r3)
    (link r3 r4)
    (link r4 r1)
    (link r2 s1-1)
    (at m1 r1)
    (dest m1 s1-1)
    (at m2 r2)
    (dest m2 s1-1)
    (foggy r1)
    (automatic s1-1)
    (listening r3)
    (listening r4))
  (:goal
    (and (forall (?m - message) (delivered ?m)) (forall (?s - station) (not (full ?s))))))
