detect:
	every: 2
