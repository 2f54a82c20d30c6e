maze-00: |-
  ....
  .##.
  ....
fixed: |-
  a..#
  .#.A
  b..B
pools: |-
  @.$!
  .#..
