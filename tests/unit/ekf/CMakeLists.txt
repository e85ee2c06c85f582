# unit tests of components/ekf
