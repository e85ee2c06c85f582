# unit tests of components/closed_loop
