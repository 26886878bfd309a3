# The world langbench builds its houses from.
#
# Object categories: the 28 training categories and the 5 held out for Novel Objects
# (BENCHMARK.md). Each category sits under a group, and every group under
# pickable_object, so goals can quantify over "fruit" as well as over "apple".
# size: real-world bounding box in metres (x, y, z with z up).
# shape: the primitive used when no real mesh is given (box | sphere | cylinder).
# colour / form / material: appearance words for referring expressions.
# uses: situations an object resolves, for Context instructions; each is unique to
#       its category across the whole catalogue.
# shares_uses_with: other categories a person could also use in those situations (a sponge
#       scrubs like a cleanser); a Context episode keeps them out of its scene, so the situation
#       picks out one category there.
# article: only where "a"/"an" cannot be read off the spelling.
# upright: open vessels (cup, bowl, mug, plate) rest only upright, their open side up, as a person
#       would put them on a shelf; other objects rest in any of their stable poses.

groups:
  fruit: food that grows on plants
  tool: things for building and fixing
  kitchenware: things for cooking and eating
  cleaning: things for cleaning
  toy: things to play with
  household: everyday household items

categories:
  ball:        {group: toy,         size: [0.07, 0.07, 0.07], shape: sphere,   colour: blue,   form: round,       material: rubber,  uses: [play a game of catch]}
  clamp:       {group: tool,        size: [0.09, 0.03, 0.12], shape: box,      colour: black,  form: c-shaped,    material: metal,   uses: [hold two boards together while the glue dries]}
  hammer:      {group: tool,        size: [0.32, 0.12, 0.03], shape: box,      colour: grey,   form: heavy,       material: metal,   uses: [drive a nail into the wall]}
  screwdriver: {group: tool,        size: [0.20, 0.03, 0.03], shape: cylinder, colour: red,    form: slender,     material: metal,   uses: [tighten a loose screw], shares_uses_with: [drill]}
  padlock:     {group: tool,        size: [0.05, 0.02, 0.08], shape: box,      colour: silver, form: small,       material: metal,   uses: [lock the garden shed]}
  scissors:    {group: tool,        size: [0.20, 0.08, 0.02], shape: box,      colour: orange, form: sharp,       material: metal,   uses: [cut a piece of paper in half], shares_uses_with: [knife], display: pair of scissors, plural: pairs of scissors}
  block:       {group: toy,         size: [0.05, 0.05, 0.05], shape: box,      colour: green,  form: cube-shaped, material: wooden,  uses: [build a little tower], shares_uses_with: [lego]}
  drill:       {group: tool,        size: [0.18, 0.07, 0.18], shape: box,      colour: yellow, form: bulky,       material: plastic, uses: [make a hole in a wooden board]}
  spatula:     {group: kitchenware, size: [0.33, 0.08, 0.02], shape: box,      colour: black,  form: flat,        material: plastic, uses: [flip the pancakes in the pan]}
  knife:       {group: kitchenware, size: [0.22, 0.03, 0.02], shape: box,      colour: silver, form: sharp,       material: metal,   uses: [slice a loaf of bread], shares_uses_with: [scissors], plural: knives}
  spoon:       {group: kitchenware, size: [0.17, 0.04, 0.02], shape: box,      colour: silver, form: slender,     material: metal,   uses: [stir the soup], shares_uses_with: [spatula]}
  plate:       {group: kitchenware, size: [0.26, 0.26, 0.02], shape: cylinder, upright: true, colour: white,  form: flat,        material: ceramic, uses: [serve dinner to a guest], shares_uses_with: [bowl]}
  sponge:      {group: cleaning,    size: [0.11, 0.07, 0.04], shape: box,      colour: yellow, form: soft,        material: foam,    uses: [wipe a spill off the floor], shares_uses_with: [cleanser]}
  cleanser:    {group: cleaning,    size: [0.07, 0.05, 0.20], shape: cylinder, colour: blue,   form: tall,        material: plastic, uses: [scrub a greasy stove], shares_uses_with: [sponge]}
  plum:        {group: fruit,       size: [0.05, 0.05, 0.05], shape: sphere,   colour: purple, form: round,       material: organic, uses: [bake a purple fruit tart]}
  pear:        {group: fruit,       size: [0.07, 0.07, 0.10], shape: sphere,   colour: green,  form: bell-shaped, material: organic, uses: [eat a juicy green fruit]}
  peach:       {group: fruit,       size: [0.07, 0.07, 0.07], shape: sphere,   colour: pink,   form: fuzzy,       material: organic, uses: [mix a bellini cocktail]}
  apple:       {group: fruit,       size: [0.08, 0.08, 0.08], shape: sphere,   colour: red,    form: round,       material: organic, uses: [keep the doctor away]}
  lemon:       {group: fruit,       size: [0.06, 0.06, 0.08], shape: sphere,   colour: yellow, form: oval,        material: organic, uses: [make a glass of lemonade]}
  can:         {group: household,   size: [0.07, 0.07, 0.12], shape: cylinder, colour: red,    form: cylindrical, material: metal,   uses: [have a cold soda]}
  box:         {group: household,   size: [0.16, 0.06, 0.20], shape: box,      colour: brown,  form: rectangular, material: cardboard, uses: [pack a gift for a friend], plural: boxes}
  banana:      {group: fruit,       size: [0.19, 0.04, 0.04], shape: box,      colour: yellow, form: curved,      material: organic, uses: [feed a hungry monkey]}
  strawberry:  {group: fruit,       size: [0.03, 0.03, 0.04], shape: sphere,   colour: red,    form: small,       material: organic, uses: [top a cake with a small red berry], plural: strawberries}
  lego:        {group: toy,         size: [0.06, 0.03, 0.02], shape: box,      colour: red,    form: studded,     material: plastic, uses: [finish building a toy castle], shares_uses_with: [block], display: Lego brick}
  rubiks cube: {group: toy,         size: [0.06, 0.06, 0.06], shape: box,      colour: multicoloured, form: cube-shaped, material: plastic, uses: [solve a colourful puzzle], display: Rubik's cube}
  book:        {group: household,   size: [0.23, 0.16, 0.03], shape: box,      colour: green,  form: rectangular, material: paper,   uses: [read a story before bed]}
  bowl:        {group: kitchenware, size: [0.16, 0.16, 0.06], shape: cylinder, upright: true, colour: white,  form: hollow,      material: ceramic, uses: [eat a serving of cereal], shares_uses_with: [spoon]}
  cup:         {group: kitchenware, size: [0.08, 0.08, 0.10], shape: cylinder, upright: true, colour: white,  form: small,       material: plastic, uses: [drink some water]}
  # Held out: never a target in training, only in Novel Objects.
  mug:          {group: kitchenware, size: [0.12, 0.09, 0.10], shape: cylinder, upright: true, colour: black,  form: round, material: ceramic, uses: [pour a hot coffee], heldout: true}
  orange:       {group: fruit,       size: [0.08, 0.08, 0.08], shape: sphere,   colour: orange, form: round, material: organic, uses: [squeeze some fresh juice], heldout: true}
  lid:          {group: kitchenware, size: [0.18, 0.18, 0.03], shape: cylinder, colour: grey,   form: flat,  material: metal,   uses: [cover a boiling pot], heldout: true}
  toy airplane: {group: toy,         size: [0.20, 0.20, 0.06], shape: box,      colour: white,  form: winged, material: plastic, uses: [pretend to fly to the moon], heldout: true}
  wrench:       {group: tool,        size: [0.25, 0.06, 0.02], shape: box,      colour: silver, form: long,  material: metal,   uses: [loosen a rusty bolt], heldout: true}

# The 11 receptacles of the house.
# kind: surface (objects lie on top) or container (objects lie inside, opens and closes).
# size: footprint and height of the furniture in metres; capacity: how many objects it holds.
receptacles:
  chair:         {kind: surface,   size: [0.50, 0.50, 0.45], capacity: 3,  display: chair}
  black_table:   {kind: surface,   size: [1.20, 0.70, 0.75], capacity: 8,  display: black table}
  brown_table:   {kind: surface,   size: [1.00, 0.60, 0.75], capacity: 7,  display: brown table}
  tv_stand:      {kind: surface,   size: [1.40, 0.45, 0.50], capacity: 6,  display: TV stand}
  sink:          {kind: surface,   size: [0.80, 0.55, 0.90], capacity: 5,  display: sink}
  left_counter:  {kind: surface,   size: [1.40, 0.60, 0.90], capacity: 8,  display: left counter}
  right_counter: {kind: surface,   size: [1.40, 0.60, 0.90], capacity: 8,  display: right counter}
  sofa:          {kind: surface,   size: [2.00, 0.90, 0.45], capacity: 8,  display: sofa}
  fridge:        {kind: container, size: [0.80, 0.70, 1.80], capacity: 8,  display: fridge, default_open: false}
  left_drawer:   {kind: container, size: [0.60, 0.55, 0.80], capacity: 4,  display: left drawer, default_open: false}
  right_drawer:  {kind: container, size: [0.60, 0.55, 0.80], capacity: 4,  display: right drawer, default_open: false}
