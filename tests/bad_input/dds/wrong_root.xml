<?xml version="1.0"?>
<config><profiles><participant profile_name="fescycle_participant"/></profiles></config>
