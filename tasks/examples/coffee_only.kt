% Coffee without water: tip a spoonful of coffee powder from the jar into the cup, put the jar back.
%
% Teach it with `kt teach tasks/examples/coffee_only.kt`, run it with `kt run tasks/examples/coffee_only.kt --seed N`.

scene "../../scenes/kitchen.xml".  % `coffee` (the jar), `cup`
include "../lib/drinks.kt".  % add(Obj), take(Obj), pour(Obj)

task coffeeonly.

% Put the carried object back in the frame of where it was picked up (docs/language.md, Params).
param pickup_put_back = 1.

expect poured(coffee, cup) >= 0.8.

schema(coffeeonly, [(add(coffee), true)], coffee.used).
