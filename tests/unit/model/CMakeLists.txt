# unit tests of components/model
