# Open-set splits, chosen like the paper's: each open set holds out about a third of the categories,
# mixing kinds (a container, a tool, a device, ...) so that an unseen category always has seen
# relatives with similar parts (a kettle's handle after mugs and teapots, a spoon after knives).
# The two unseen sets are disjoint.
open_set_a:
  unseen: [kettle, wineglass, spoon, screwdriver, toothbrush, lightbulb, banana, mouse, stapler, lotionpump, binoculars]
open_set_b:
  unseen: [teapot, cup, hammer, scissors, pen, flashlight, apple, phone, gamecontroller, camera, eyeglasses]
# Open Set A's development split: A's unseen categories set aside (in neither train nor test), and five of
# its seen categories, of different kinds and each with seen relatives, held out as unseen, to choose
# models by their IoU on new categories without touching A's test categories.
open_set_a_dev:
  of: open_set_a
  unseen: [teapot, hammer, flashlight, phone, headphones]
# Of seen categories, objects whose index % 5 == 4 are test objects (20 %); the rest train.
test_every: 5
