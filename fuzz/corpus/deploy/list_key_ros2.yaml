? [a, b]
: {ros__parameters: {controller: {}}}
