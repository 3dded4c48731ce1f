# Walk in place for 30 s: the start event walks without a velocity.
name: walk_in_place
description: stand 1 s, walk in place 30 s, stop, stand 2 s
duration_s: 33.0
timeline:
  - {t_s: 1.0, start: true}
  - {t_s: 31.0, stop: true}
