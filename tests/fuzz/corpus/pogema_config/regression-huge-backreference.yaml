environment:
  num_agents: 2
  map_name: nullm```\\\\\\\\\\\~0n\3333333333333333333333333333333\\\\St9exceptiÿÿÿÿo\\\\\\\\\\~0n\\\\\St9except\\\St9exceptiÿÿÿÿo\\\\\\\\\\~0n\\\\\St9exception1]',(open]
algro ma
