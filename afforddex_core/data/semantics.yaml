# Which (intention, contact part) pairs are meaningful for each object category.
# Intentions: use, hold, lift, handover. Parts are named by construction in the
# object generators. Handing an object over means holding the part that leaves
# the useful part (handle) free for the receiver.
# Keys: parts (all labelled parts), then one list of meaningful parts per intention.
mug:            {parts: [handle, body, rim], use: [handle], hold: [handle, body], lift: [handle, body, rim], handover: [body]}
cup:            {parts: [body, rim], use: [body], hold: [body], lift: [body, rim], handover: [body]}
bowl:           {parts: [body, rim], use: [body], hold: [body, rim], lift: [rim, body], handover: [body]}
bottle:         {parts: [cap, neck, body], use: [body], hold: [body, neck], lift: [neck, body, cap], handover: [body]}
wineglass:      {parts: [bowl, stem, base], use: [stem], hold: [stem, bowl], lift: [stem, base], handover: [bowl]}
teapot:         {parts: [handle, spout, lid, body], use: [handle], hold: [handle, body], lift: [handle, lid], handover: [body]}
kettle:         {parts: [handle, spout, lid, body], use: [handle], hold: [handle], lift: [handle], handover: [body]}
knife:          {parts: [handle, blade], use: [handle], hold: [handle], lift: [handle], handover: [blade]}
spoon:          {parts: [handle, head], use: [handle], hold: [handle], lift: [handle], handover: [head]}
hammer:         {parts: [handle, head], use: [handle], hold: [handle], lift: [handle, head], handover: [head]}
screwdriver:    {parts: [handle, shaft], use: [handle], hold: [handle, shaft], lift: [handle], handover: [shaft]}
wrench:         {parts: [handle, head], use: [handle], hold: [handle], lift: [handle, head], handover: [head]}
scissors:       {parts: [handle, blade], use: [handle], hold: [handle], lift: [handle, blade], handover: [blade]}
pen:            {parts: [body, cap, tip], use: [body], hold: [body], lift: [body, cap], handover: [body, cap]}
toothbrush:     {parts: [handle, head], use: [handle], hold: [handle], lift: [handle], handover: [head]}
flashlight:     {parts: [body, head, switch], use: [body], hold: [body, head], lift: [body], handover: [head]}
fryingpan:      {parts: [handle, body], use: [handle], hold: [handle], lift: [handle], handover: [body]}
lightbulb:      {parts: [bulb, base], use: [bulb], hold: [bulb, base], lift: [bulb, base], handover: [base]}
cylinder:       {parts: [body], use: [body], hold: [body], lift: [body], handover: [body]}
apple:          {parts: [body], use: [body], hold: [body], lift: [body], handover: [body]}
banana:         {parts: [body], use: [body], hold: [body], lift: [body], handover: [body]}
phone:          {parts: [body, screen], use: [body], hold: [body], lift: [body], handover: [body]}
mouse:          {parts: [body], use: [body], hold: [body], lift: [body], handover: [body]}
gamecontroller: {parts: [handle, body], use: [handle], hold: [handle, body], lift: [body, handle], handover: [body]}
stapler:        {parts: [top, base], use: [top], hold: [top, base], lift: [base, top], handover: [base]}
triggersprayer: {parts: [trigger, neck, body], use: [trigger], hold: [body, neck], lift: [neck, body], handover: [body]}
lotionpump:     {parts: [pump, body], use: [pump], hold: [body], lift: [body, pump], handover: [body]}
powerdrill:     {parts: [handle, trigger, body], use: [handle], hold: [handle, body], lift: [handle, body], handover: [body]}
camera:         {parts: [body, lens], use: [body], hold: [body, lens], lift: [body], handover: [body]}
binoculars:     {parts: [body, eyepiece], use: [body], hold: [body], lift: [body], handover: [body]}
headphones:     {parts: [headband, earcup], use: [earcup], hold: [headband, earcup], lift: [headband], handover: [headband]}
eyeglasses:     {parts: [frame, temple, lens], use: [temple], hold: [frame, temple], lift: [frame, temple], handover: [frame]}
# The extra categories (objects/household.py, dataset/release_extra): training categories beyond the default release.
dumbbell:       {parts: [handle, weight], use: [handle], hold: [handle], lift: [handle, weight], handover: [weight]}
bucket:         {parts: [handle, body], use: [handle], hold: [handle, body], lift: [handle], handover: [body]}
padlock:        {parts: [shackle, body], use: [body], hold: [body], lift: [shackle, body], handover: [body]}
toolbox:        {parts: [handle, body], use: [handle], hold: [handle, body], lift: [handle], handover: [body]}
iron:           {parts: [handle, body], use: [handle], hold: [handle], lift: [handle, body], handover: [body]}
dustpan:        {parts: [handle, scoop], use: [handle], hold: [handle], lift: [handle, scoop], handover: [scoop]}
