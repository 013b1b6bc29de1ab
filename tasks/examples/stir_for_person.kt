% The person pours the water, the robot stirs it: a `human` subtask the robot waits for.
%
% fill(water) is the person's: the robot says "Your turn", waits until the person says "i added water"
% (the prelude's rule `on say(i, added, Obj): Obj.used.`), then takes the spoon and stirs.
% Teach it with `kt teach tasks/examples/stir_for_person.kt` (the demonstration script has the person's
% part too), run it with `kt run tasks/examples/stir_for_person.kt --scenario scenarios/person_pours.scn`.

scene "../../scenes/kitchen.xml".  % `water` (bottle), `spoon`, `cup`

task stirwater.

% Put the carried object back in the frame of where it was picked up (docs/language.md, Params).
param pickup_put_back = 1.

expect poured(water, cup) >= 0.8.
expect stirred(spoon, cup).

human fill(water) -> water.used.

schema(stirwater, [(fill(water), true), (use(spoon), water.used)], spoon.used).
schema(use(Obj), [(take(Obj), hand.free), (mix(Obj), Obj.taken)], Obj.used).

open take(Obj) -> Obj.taken.
open mix(Obj) -> Obj.used.
