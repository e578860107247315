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
# Two more folds of the same kind, each holding out five other seen categories (no category is held out by two
# folds), so that a choice made on held-out categories can be checked on three sets of them rather than fitted
# to one. Fold 2's held-out part names all occur in its training; fold 3's pen tip and eyeglasses' frame and
# temple do not (as fold 1's earcup, headband and lid, and Open Set A's test has new part names).
open_set_a_dev2:
  of: open_set_a
  unseen: [mug, knife, camera, bottle, powerdrill]
open_set_a_dev3:
  of: open_set_a
  unseen: [cup, wrench, gamecontroller, pen, eyeglasses]
# Of seen categories, objects whose index % 5 == 4 are test objects (20 %); the rest train.
test_every: 5
