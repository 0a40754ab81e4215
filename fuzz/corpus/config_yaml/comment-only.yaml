# nothing set
