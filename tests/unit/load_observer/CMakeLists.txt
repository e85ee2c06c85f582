# unit tests of components/load_observer
