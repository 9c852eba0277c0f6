format: jb-book
root: book/intro
parts:
  - caption: The model
    chapters:
      - file: book/system_model
      - file: book/propulsion
      - file: book/msee_problem
  - caption: The mathematics
    chapters:
      - file: book/bounds
  - caption: The four blocks
    chapters:
      - file: book/p1_schedule
      - file: book/p2_relay
      - file: book/p3_jamming
      - file: book/p4_trajectory
  - caption: Algorithms and results
    chapters:
      - file: book/algorithms
      - file: book/results
      - file: book/results_local_optima
      - file: book/how_far_from_optimal
  - caption: Under the hood
    chapters:
      - file: book/under_the_hood
      - file: book/single_block_benchmarks
      - file: book/complexity
  - caption: Explore and practise
    chapters:
      - file: book/explore
      - file: book/exercises
  - caption: For instructors
    chapters:
      - file: book/course
      - file: book/notation
      - file: book/glossary
  - caption: Back matter
    chapters:
      - file: book/errata
      - file: book/equation_map
      - file: book/references
