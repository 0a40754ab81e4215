detect: {every: 1}
---
detect: {every: 2}
