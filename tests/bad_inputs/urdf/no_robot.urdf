<?xml version="1.0"?>
<robt name="r"/>
