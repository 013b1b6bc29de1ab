% Drop the tea bag into the empty cup: pick it up by its tag from above, carry it over the cup, let go.
%
% Teach it with `kt teach tasks/examples/tea_bag.kt`, run it with `kt run tasks/examples/tea_bag.kt --seed N`.
% add(Obj), take(Obj) and pour(Obj) come from the shared library; here add(tea) is taught.

scene "../../scenes/kitchen.xml".  % `tea` (the tea bag), `cup`
include "../lib/drinks.kt".

task teabag.

% The tea bag's centre of mass must end up inside the cup's inner volume.
expect inside(tea, cup).

schema(teabag, [(add(tea), true)], tea.used).
