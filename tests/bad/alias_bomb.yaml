# 'Billion laughs': aliases nested 9 levels, used as 'links'. Must be refused
# quickly, without expanding it.
# expect: 15:1 lol unknown key 'lol'
# expect: 23:5 links[0] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[1] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[2] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[3] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[4] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[5] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[6] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[7] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# expect: 23:5 links[8] expected a mapping (one link: joint, DH row and inertial data), got a list of 9
# max-cpu-seconds: 5
name: arm
lol:
  - &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]
  - &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
  - &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
  - &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
  - &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]
  - &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]
  - &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]
  - &h [*g, *g, *g, *g, *g, *g, *g, *g, *g]
  - &i [*h, *h, *h, *h, *h, *h, *h, *h, *h]
links: *i
