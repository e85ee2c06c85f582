# unit tests of components/differentiator
