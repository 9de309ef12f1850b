(define (problem blocks-axioms-p01)
  (:domain blocks-axioms)
  (:objects
    b1 b2 b3 b4 - block)
  (:init
    (fragile b2)
    (on b3 table)
    (on b4 b3)
    (on b2 b4)
    (on b1 b2))
  (:goal
    (and (above b1 b4)
         (tower-top b1)
         (on b3 table)
         (on b2 table)
         (holding-nothing))))
