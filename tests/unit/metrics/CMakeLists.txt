# unit tests of components/metrics
