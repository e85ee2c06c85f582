# unit tests of components/sliding_mode_control
