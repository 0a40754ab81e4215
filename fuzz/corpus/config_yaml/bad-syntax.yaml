enhance: [
