# unit tests of components/scenario
