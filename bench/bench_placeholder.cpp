namespace aquavis {}
