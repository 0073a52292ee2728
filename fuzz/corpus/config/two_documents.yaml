robot: {mass: 5}
---
robot: {mass: 6}
