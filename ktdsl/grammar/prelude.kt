% The standard prelude: world rules, loaded before every task file.
%
% A rule is `on event, guard, ...: effect, ....`. The event is unified with what the
% Robot Manager reports; each guard must unify with a fact of that event (`near(Obj)`:
% the object whose proximity sphere holds the TCP, `holding(Obj)`: the object in the
% gripper). Effects set a state variable, clear it (`~`), or hand a behaviour to the person.

% Nothing is in the gripper when the robot starts.
on start: hand.free.

% Closing the gripper next to an object takes it.
on gripper(close), near(Obj): Obj.taken, ~hand.free.

% Opening the gripper while holding an object releases it: the object has been used.
on gripper(open), holding(Obj): Obj.used, ~Obj.taken, hand.free.

% "I add water": the person takes over add(water) and the robot leaves it to them.
on say(i, add, Obj): assign(add(Obj)).

% "I added water": the person has done it, so the ingredient is in (the post-condition of add(water)).
on say(i, added, Obj): Obj.used.

% A held object that slips out of the closed gripper (perception reports it `dropped`) is no longer
% taken, and the hand is free again: the subtask that took it is allocated anew and runs again.
on percept(dropped, Obj): ~Obj.taken, hand.free.
