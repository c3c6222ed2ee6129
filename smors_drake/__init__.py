"""smors-drake: model, simulate, control and analyse SMORS, the soft fully actuated hexarotor
(Ryll & Katzschmann, ICRA 2022), in Drake."""
