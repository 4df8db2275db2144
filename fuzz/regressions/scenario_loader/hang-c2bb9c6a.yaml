,ame:
 d).
duratie:
 d).
duration_s: 3.0
on_s: 3.0
seed: È
